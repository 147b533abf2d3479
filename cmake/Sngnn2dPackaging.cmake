# What `cmake --install` adds to the libraries, headers and programs that each folder installs,
# and the Debian package of it all (`cpack -G DEB`). docs/packaging.md describes the result.
include_guard(GLOBAL)
include(CMakePackageConfigHelpers)

# The shipped models and their card, next to the QoS profiles in <prefix>/share/sngnn2d/.
file(GLOB SNGNN2D_SHIPPED_MODELS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/*.model)
install(FILES ${SNGNN2D_SHIPPED_MODELS} ${PROJECT_SOURCE_DIR}/models/MODEL_CARD.md
        DESTINATION ${SNGNN2D_INSTALL_MODELDIR})

# The CMake package: sngnn2dTargets (namespace sngnn2d::), sngnn2dConfig.cmake, the version file.
get_property(SNGNN2D_CONFIG_PARTS GLOBAL PROPERTY SNGNN2D_INSTALLED_PARTS)
list(JOIN SNGNN2D_CONFIG_PARTS ", " SNGNN2D_CONFIG_PARTS_TEXT)
install(EXPORT sngnn2dTargets NAMESPACE sngnn2d:: DESTINATION ${SNGNN2D_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sngnn2dConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/sngnn2dConfig.cmake
  INSTALL_DESTINATION ${SNGNN2D_INSTALL_CMAKEDIR}
  PATH_VARS SNGNN2D_INSTALL_MODELDIR SNGNN2D_INSTALL_QOSDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/sngnn2dConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/sngnn2dConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/sngnn2dConfigVersion.cmake
        DESTINATION ${SNGNN2D_INSTALL_CMAKEDIR})

# ---- Debian package (scripts/package.sh) ---------------------------------------------------------
# One package, sngnn2d, with the programs, the libraries, the headers, the CMake package and the
# data files, installed under /usr. The run-time libraries it links are found by dpkg-shlibdeps;
# the -dev packages listed are those that sngnn2dConfig.cmake finds (find_dependency) for the
# parts of this build.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sngnn2d)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "The SNGNN-2D engine (scene graph + R-GCN inference) turns the people, objects and walls around a\n"
    "robot into a robot-centred social cost map. This package holds the engine, adapters, training,\n"
    "simulator and Fast DDS component libraries with their headers and CMake package\n"
    "(find_package(sngnn2d)), the programs sngnn2d, sngnn2d_node and the examples, the shipped QoS\n"
    "profiles and the trained models.")
list(JOIN CPACK_PACKAGE_DESCRIPTION "" CPACK_PACKAGE_DESCRIPTION)
set(CPACK_PACKAGE_CONTACT "sngnn2d maintainers <maintainers@users.noreply.sngnn2d.example>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # sngnn2d_<version>_<arch>.deb
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(sngnn2d_deb_depends "libeigen3-dev (>= 3.3)")
if(SNGNN2D_BUILD_ADAPTERS)
  list(APPEND sngnn2d_deb_depends "libopencv-dev (>= 4)" libyaml-cpp-dev)
endif()
if(SNGNN2D_BUILD_TRAINING)
  list(APPEND sngnn2d_deb_depends libboost-dev)
endif()
if(SNGNN2D_BUILD_COMPONENT)
  list(APPEND sngnn2d_deb_depends "libfastrtps-dev (>= 2.9)" libfastcdr-dev)
endif()
list(JOIN sngnn2d_deb_depends ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
include(CPack)
