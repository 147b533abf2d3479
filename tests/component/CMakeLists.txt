# Tests of sngnn2d::component: units without DDS traffic, and loopback integration with real
# participants (127.0.0.1 only, one domain id per test, see dds_test_util.hpp).
if(NOT SNGNN2D_BUILD_COMPONENT OR NOT TARGET sngnn2d_component)
  return()
endif()

sngnn2d_add_test(test_component_units
  SOURCES test_latest_queue.cpp test_config.cpp test_messages.cpp
  LIBS sngnn2d::component)
# Shared-memory segments left by a crashed run are cleaned by Fast DDS's own tool (it removes only
# segments whose owner is gone), before any test with participants runs.
find_program(SNGNN2D_FASTDDS_CLI fastdds)
if(SNGNN2D_FASTDDS_CLI)
  add_test(NAME component_shm_clean COMMAND ${SNGNN2D_FASTDDS_CLI} shm clean)
  set_tests_properties(component_shm_clean PROPERTIES FIXTURES_SETUP sngnn2d_dds TIMEOUT 60)
  # And after them: a process a test kills (SIGKILL) leaves its segments in /dev/shm.
  add_test(NAME component_shm_clean_after COMMAND ${SNGNN2D_FASTDDS_CLI} shm clean)
  set_tests_properties(component_shm_clean_after PROPERTIES FIXTURES_CLEANUP sngnn2d_dds TIMEOUT 60)
endif()

# sngnn2d_component_dds_test(<name> SOURCES ... LIBS ...): as sngnn2d_add_test, for tests with
# real participants: they need the shared-memory clean-up first and must finish in 2 minutes.
function(sngnn2d_component_dds_test name)
  sngnn2d_add_test(${name} FASTDDS TIMEOUT 120 ${ARGN}
    PROPERTIES FIXTURES_REQUIRED sngnn2d_dds LABELS dds)
  target_compile_definitions(${name} PRIVATE SNGNN2D_NODE_EXE="$<TARGET_FILE:sngnn2d_node>")
endfunction()

sngnn2d_component_dds_test(test_component_loopback
  SOURCES test_loopback.cpp
  LIBS sngnn2d::component sngnn2d::adapters)
sngnn2d_component_dds_test(test_component_costmap_client
  SOURCES test_costmap_client.cpp
  LIBS sngnn2d::component)
sngnn2d_component_dds_test(test_component_node
  SOURCES test_node.cpp
  LIBS sngnn2d::component)
add_dependencies(test_component_node sngnn2d_node)
if(TARGET scene_player AND TARGET costmap_viewer)
  target_compile_definitions(test_component_node PRIVATE
    SNGNN2D_SCENE_PLAYER_EXE="$<TARGET_FILE:scene_player>"
    SNGNN2D_COSTMAP_VIEWER_EXE="$<TARGET_FILE:costmap_viewer>")
  add_dependencies(test_component_node scene_player costmap_viewer)
endif()

# Faults with real processes: publisher and node killed and restarted, damaged model files, a
# second node on the same topics (test_faults.cpp).
sngnn2d_component_dds_test(test_component_faults
  SOURCES test_faults.cpp
  LIBS sngnn2d::component)
add_dependencies(test_component_faults sngnn2d_node)
if(TARGET scene_player)
  target_compile_definitions(test_component_faults PRIVATE
    SNGNN2D_SCENE_PLAYER_EXE="$<TARGET_FILE:scene_player>")
  add_dependencies(test_component_faults scene_player)
endif()

# Every example prints --help and refuses bad arguments with a non-zero code.
if(TARGET scene_player)
  foreach(example scene_player costmap_viewer)
    add_test(NAME example_${example}_help COMMAND ${example} --help)
    add_test(NAME example_${example}_bad_argument COMMAND ${example} --no-such-flag)
    set_tests_properties(example_${example}_bad_argument PROPERTIES WILL_FAIL TRUE)
  endforeach()
  add_test(NAME example_embed_component_usage COMMAND embed_component)
  set_tests_properties(example_embed_component_usage PROPERTIES WILL_FAIL TRUE)
endif()

# Cross-vendor test: Cyclone DDS's idlc generates C from the same IDL (build tree only).
find_package(CycloneDDS QUIET)
find_program(SNGNN2D_IDLC idlc)
if(CycloneDDS_FOUND AND SNGNN2D_IDLC)
  enable_language(C)
  set(cyc_out ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
  set(cyc_sources "")
  set(cyc_includes "")
  foreach(pkg builtin_interfaces std_msgs geometry_msgs)
    list(APPEND cyc_includes -I ${SNGNN2D_IDL_DIR}/${pkg})
  endforeach()
  foreach(pkg builtin_interfaces std_msgs geometry_msgs nav_msgs sngnn2d_msgs)
    add_custom_command(
      OUTPUT ${cyc_out}/${pkg}.c ${cyc_out}/${pkg}.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${cyc_out}
      COMMAND ${SNGNN2D_IDLC} -x final ${cyc_includes} -o ${cyc_out} ${SNGNN2D_IDL_DIR}/${pkg}/${pkg}.idl
      DEPENDS ${SNGNN2D_IDL_DIR}/${pkg}/${pkg}.idl
      COMMENT "idlc (Cyclone DDS) ${pkg}.idl"
      VERBATIM)
    list(APPEND cyc_sources ${cyc_out}/${pkg}.c)
  endforeach()
  # Cyclone's headers have the same names as fastddsgen's: give the test unambiguous wrappers.
  foreach(pkg nav_msgs sngnn2d_msgs)
    file(WRITE ${cyc_out}/wrap/${pkg}_cyclone.h "#pragma once\n#include \"${cyc_out}/${pkg}.h\"\n")
  endforeach()
  add_library(sngnn2d_test_cyclone_types STATIC ${cyc_sources})
  target_include_directories(sngnn2d_test_cyclone_types SYSTEM PUBLIC ${cyc_out}/wrap)
  target_include_directories(sngnn2d_test_cyclone_types PRIVATE ${cyc_out})
  target_link_libraries(sngnn2d_test_cyclone_types PUBLIC CycloneDDS::ddsc)
  target_compile_options(sngnn2d_test_cyclone_types PRIVATE -w)
  sngnn2d_component_dds_test(test_component_cyclone SOURCES test_cyclone.cpp
    LIBS sngnn2d::component sngnn2d::adapters sngnn2d_test_cyclone_types)
  add_dependencies(test_component_cyclone sngnn2d_node)
else()
  message(STATUS "Cyclone DDS (cyclonedds-dev, idlc) not found: cross-vendor test not built")
endif()
