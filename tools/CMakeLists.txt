# The `sngnn2d` command-line tool: one binary, one subcommand per cmd_<name>.cpp.
find_package(CLI11 REQUIRED)
# The importer of the authors' checkpoint (zip + restricted unpickler): not engine material, so a
# library of its own that the tool and tests/tools link.
add_library(sngnn2d_authors_import STATIC authors_import.cpp)
target_include_directories(sngnn2d_authors_import PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sngnn2d_authors_import PUBLIC sngnn2d::engine PRIVATE sngnn2d_build_flags)
add_executable(sngnn2d main.cpp cmd_infer.cpp cmd_graph.cpp cmd_init_model.cpp
               cmd_interactions.cpp cmd_import_authors.cpp)
target_link_libraries(sngnn2d PRIVATE sngnn2d::engine sngnn2d::adapters sngnn2d_authors_import CLI11::CLI11
                      nlohmann_json::nlohmann_json sngnn2d_build_flags)
# SNGNN2D_BUILD_TOOLS needs the adapters and the training library (top-level CMakeLists.txt).
target_sources(sngnn2d PRIVATE cmd_generate.cpp cmd_bootstrap.cpp cmd_train.cpp
               cmd_eval.cpp)
target_link_libraries(sngnn2d PRIVATE sngnn2d::training nlohmann_json::nlohmann_json)
target_compile_definitions(sngnn2d PRIVATE SNGNN2D_HAVE_TRAINING)
if(TARGET sngnn2d_sim)
  target_sources(sngnn2d PRIVATE cmd_navsim.cpp cmd_sim_snapshots.cpp)
  target_link_libraries(sngnn2d PRIVATE sngnn2d::sim)
  target_compile_definitions(sngnn2d PRIVATE SNGNN2D_HAVE_SIM)
  # navsim --via-dds: the maps come from the DDS component over loopback.
  if(TARGET sngnn2d_component)
    target_sources(sngnn2d PRIVATE dds_cost_source.cpp)
    target_link_libraries(sngnn2d PRIVATE sngnn2d::component)
    target_compile_definitions(sngnn2d PRIVATE SNGNN2D_NAVSIM_DDS)
  endif()
endif()
sngnn2d_install_programs(sngnn2d)
