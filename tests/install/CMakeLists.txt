# The package as a user gets it (docs/packaging.md):
#  - install_consumer (label install): `cmake --install` of this build to a temporary prefix, then
#    examples/find_package_consumer configured against it (-DCMAKE_PREFIX_PATH), built and run; the
#    printed map must cost more next to the person on the left than on the right. With the
#    component, also the component consumer and the installed sngnn2d_node, which must find the
#    installed QoS file next to itself.
#  - package_deb (label package): `cpack -G DEB` of this build, inspected with dpkg-deb.
# Both use the built tree as it is: run them after a full build (scripts/test.sh does).
set(launcher "")
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(launcher ${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
add_test(NAME install_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh
          ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER}
          $<BOOL:${SNGNN2D_BUILD_COMPONENT}> "${launcher}")
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 300
                     FIXTURES_REQUIRED sngnn2d_dds RESOURCE_LOCK sngnn2d_install_tree)

find_program(SNGNN2D_DPKG_DEB dpkg-deb)
if(SNGNN2D_DPKG_DEB)
  add_test(NAME package_deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_deb.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(package_deb PROPERTIES LABELS package TIMEOUT 600
                       RESOURCE_LOCK sngnn2d_install_tree)
else()
  message(STATUS "dpkg-deb not found: package_deb not registered")
endif()
