# Tests of idl/: the ROS 2 .msg files and the IDL agree (no DDS needed), and idl/README.md's
# Cyclone idlc commands work as written (run verbatim from the README by run_readme_command.cmake).
sngnn2d_add_test(test_idl_msg SOURCES test_idl_msg.cpp PROPERTIES LABELS idl)

find_program(SNGNN2D_IDLC idlc)
find_package(CycloneDDS QUIET)
if(SNGNN2D_IDLC AND CycloneDDS_FOUND)
  enable_language(C)
  get_filename_component(idlc_dir ${SNGNN2D_IDLC} DIRECTORY)
  get_filename_component(cc_dir ${CMAKE_C_COMPILER} DIRECTORY)
  set(expect "")
  foreach(pkg builtin_interfaces std_msgs geometry_msgs nav_msgs tf2_msgs people_msgs sngnn2d_msgs)
    list(APPEND expect ${pkg}.c ${pkg}.h ${pkg}.o)
  endforeach()
  # The README's compile block says `cc`; Cyclone's headers must be where cc looks (cyclonedds-dev
  # puts them in /usr/include).
  add_test(NAME idl_readme_idlc
    COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/idl/README.md
      "-DTAGS=idlc-c;idlc-c-compile" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/readme_idlc
      -DWORKDIR=${PROJECT_SOURCE_DIR} "-DTOOL_DIRS=${idlc_dir};${cc_dir}" -DFRESH=ON
      "-DEXPECT=${expect}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_readme_command.cmake)
  set_tests_properties(idl_readme_idlc PROPERTIES LABELS idl TIMEOUT 120)
else()
  message(STATUS "Cyclone DDS (cyclonedds-dev, idlc) not found: idl_readme_idlc not registered")
endif()
