# Tests of sngnn2d::sim (docs/navigation.md lists what each checks).
sngnn2d_add_test(test_astar SOURCES test_astar.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_social_force SOURCES test_social_force.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_metrics SOURCES test_metrics.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_gmm SOURCES test_gmm.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_sim_world SOURCES test_world.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_navigation SOURCES test_navigation.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_sim_report SOURCES test_report.cpp LIBS sngnn2d::sim)
sngnn2d_add_test(test_sim_snapshots SOURCES test_snapshots.cpp LIBS sngnn2d::sim)

# The command line as scripts call it, the real `sngnn2d` binary run as a process: a few
# episodes, well under a minute (CI smoke test).
if(TARGET sngnn2d AND TARGET sngnn2d_sim)
  find_package(nlohmann_json 3.9 REQUIRED)
  sngnn2d_add_test(test_navsim_cli FASTDDS SOURCES test_navsim_cli.cpp
    LIBS nlohmann_json::nlohmann_json)
  add_dependencies(test_navsim_cli sngnn2d)
  target_compile_definitions(test_navsim_cli PRIVATE SNGNN2D_TOOL="$<TARGET_FILE:sngnn2d>")
  if(TARGET sngnn2d_component)  # the tool then has navsim --via-dds (tools/CMakeLists.txt)
    target_compile_definitions(test_navsim_cli PRIVATE SNGNN2D_NAVSIM_DDS)
  endif()
endif()
