# Tests of sngnn2d::training (the library only: no tools/ sources are compiled in).
sngnn2d_add_test(test_generator SOURCES test_generator.cpp LIBS sngnn2d::training)
sngnn2d_add_test(test_bootstrap SOURCES test_bootstrap.cpp LIBS sngnn2d::training)
sngnn2d_add_test(test_teacher SOURCES test_teacher.cpp LIBS sngnn2d::training)
sngnn2d_add_test(test_gradients SOURCES test_gradients.cpp LIBS sngnn2d::training)
sngnn2d_add_test(test_optimizer SOURCES test_optimizer.cpp LIBS sngnn2d::training)
sngnn2d_add_test(test_pipeline SOURCES test_pipeline.cpp LIBS sngnn2d::training)
sngnn2d_add_test(test_eval SOURCES test_eval.cpp LIBS sngnn2d::training)

# The whole pipeline script at its smoke size (about 20 s): SocNav1 -> SNGNN-1D -> scenes ->
# bootstrap -> SNGNN-2D -> metrics, then (--dynamic) the dynamic set and the velocity-aware
# student with its metrics, the simulator snapshots and the fine-tuned student, and (--paper) the
# SNGNN-2D on the paper schema with its metrics. Exit code 2 (SocNav1 absent) counts as skipped.
if(TARGET sngnn2d)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/train_all_quick)
  add_test(NAME TrainAll.QuickRunCompletes
           COMMAND bash -c "rm -rf '${work}' && exec bash '${PROJECT_SOURCE_DIR}/scripts/train-all.sh' --quick --dynamic --paper --work '${work}'")
  set_tests_properties(TrainAll.QuickRunCompletes PROPERTIES
    ENVIRONMENT "SNGNN2D_TOOL=$<TARGET_FILE:sngnn2d>;SNGNN2D_SOCNAV1_DIR=${PROJECT_SOURCE_DIR}/../shared/data/socnav1"
    SKIP_RETURN_CODE 2 TIMEOUT 600)
endif()

# generate and bootstrap (static pin, dynamic teacher, resume refusal) through the real binary.
if(TARGET sngnn2d)
  sngnn2d_add_test(test_bootstrap_cli SOURCES test_bootstrap_cli.cpp
    LIBS sngnn2d::training nlohmann_json::nlohmann_json)
  add_dependencies(test_bootstrap_cli sngnn2d)
  target_compile_definitions(test_bootstrap_cli PRIVATE SNGNN2D_TOOL="$<TARGET_FILE:sngnn2d>")
endif()

# The shipped dynamic student against the checks of issue 14 (skips without the model).
sngnn2d_add_test(test_student SOURCES test_student.cpp LIBS sngnn2d::training)

# The student's commands (train-2d --graph-schema dynamic --mirror, graph, infer, eval) through
# the real binary.
if(TARGET sngnn2d)
  sngnn2d_add_test(test_student_cli SOURCES test_student_cli.cpp
    LIBS sngnn2d::engine nlohmann_json::nlohmann_json)
  add_dependencies(test_student_cli sngnn2d)
  target_compile_definitions(test_student_cli PRIVATE SNGNN2D_TOOL="$<TARGET_FILE:sngnn2d>")
endif()

# Training on the paper schema (graph schema 3): init-model and train-2d --graph-schema paper on a
# tiny static bootstrap folder, eval on the result, the refusal of a static --init.
if(TARGET sngnn2d)
  sngnn2d_add_test(test_paper_cli SOURCES test_paper_cli.cpp
    LIBS sngnn2d::engine nlohmann_json::nlohmann_json)
  add_dependencies(test_paper_cli sngnn2d)
  target_compile_definitions(test_paper_cli PRIVATE SNGNN2D_TOOL="$<TARGET_FILE:sngnn2d>")
endif()
