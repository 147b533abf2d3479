# Soak test of sngnn2d_node (README.md here): soak_node starts a real node process, loads it with
# N robots at R Hz for D seconds, checks its promises and exits non-zero when one is broken.
# ctest runs a one-minute soak (label soak); the ten-minute run is a documented command.
if(NOT SNGNN2D_BUILD_COMPONENT OR NOT TARGET sngnn2d_node)
  return()
endif()

find_package(CLI11 REQUIRED)

add_executable(soak_node soak_node.cpp)
target_link_libraries(soak_node PRIVATE sngnn2d::component CLI11::CLI11
                      nlohmann_json::nlohmann_json sngnn2d_build_flags)
target_compile_definitions(soak_node PRIVATE
  SNGNN2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SNGNN2D_NODE_EXE="$<TARGET_FILE:sngnn2d_node>")
add_dependencies(soak_node sngnn2d_node)

# One minute at the default load (5 robots x 30 Hz, 1 % invalid). It needs the shared-memory
# clean-up fixture of the component's DDS tests (tests/component/CMakeLists.txt: fixture
# sngnn2d_dds, set up by component_shm_clean; ctest resolves fixture names project-wide).
# Under a sanitizer RSS says nothing about leaks (AddressSanitizer keeps freed memory in a
# quarantine of up to 256 MiB, ThreadSanitizer its shadow): LeakSanitizer checks leaks there, the
# normal build checks the RSS.
set(soak_rss "")
if(SNGNN2D_SANITIZE)
  set(soak_rss --rss-growth-mib 1024 --rss-slope-kib-per-min 1e9)
endif()
add_test(NAME soak_short
  COMMAND soak_node --duration 60 --report ${CMAKE_CURRENT_BINARY_DIR}/soak_short.json ${soak_rss})
set_tests_properties(soak_short PROPERTIES LABELS soak TIMEOUT 180 FIXTURES_REQUIRED sngnn2d_dds)
if(SNGNN2D_FASTDDS_TEST_ENV)  # tests/CMakeLists.txt; the node child inherits it
  set_tests_properties(soak_short PROPERTIES ${SNGNN2D_FASTDDS_TEST_ENV})
endif()
