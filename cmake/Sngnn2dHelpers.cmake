# Helpers shared by the libraries of sngnn2d (docs/contributing.md, docs/packaging.md).
include_guard(GLOBAL)
include(GNUInstallDirs)

# Where the data files go, relative to the install prefix (the package config file and
# component/src/qos.cpp use the same places).
set(SNGNN2D_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/sngnn2d)
set(SNGNN2D_INSTALL_QOSDIR ${SNGNN2D_INSTALL_DATADIR}/qos)
set(SNGNN2D_INSTALL_MODELDIR ${SNGNN2D_INSTALL_DATADIR}/models)
set(SNGNN2D_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sngnn2d)

# sngnn2d_add_library(NAME <part> SOURCES <file>...
#                     [PUBLIC_DEPS <target>...] [PRIVATE_DEPS <target>...]
#                     [BUILD_ONLY_DEPS <target>...])
#
# Library sngnn2d_<part> (alias and exported name sngnn2d::<part>) from SOURCES and the headers of
# <current folder>/include, compiled as C++20, position independent, with the project's warning
# flags (sngnn2d_build_flags, never passed on to users of the installed package):
#  - PUBLIC_DEPS: used by the public headers; the package config file must find them.
#  - PRIVATE_DEPS: compiled libraries used by the sources only. A static library still passes them
#    on to the link of its users, so the package config file finds these as well.
#  - BUILD_ONLY_DEPS: header-only libraries used by the sources only (nlohmann_json): needed to
#    compile, never to link, so the installed package does not ask for them.
# The library and its include tree are installed (export set sngnn2dTargets); the part is recorded
# in the global property SNGNN2D_INSTALLED_PARTS for the package config file.
function(sngnn2d_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;BUILD_ONLY_DEPS" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_SOURCES OR ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sngnn2d_add_library: needs NAME and SOURCES (unexpected arguments: "
                        "'${ARG_UNPARSED_ARGUMENTS}')")
  endif()
  set(target sngnn2d_${ARG_NAME})
  add_library(${target} ${ARG_SOURCES})
  add_library(sngnn2d::${ARG_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target}
    PUBLIC ${ARG_PUBLIC_DEPS}
    PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:sngnn2d_build_flags>)
  foreach(dep IN LISTS ARG_BUILD_ONLY_DEPS)
    target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:${dep}>)
  endforeach()
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${ARG_NAME})
  install(TARGETS ${target} EXPORT sngnn2dTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
  set_property(GLOBAL APPEND PROPERTY SNGNN2D_INSTALLED_PARTS ${ARG_NAME})
endfunction()

# sngnn2d_install_programs(<target>...): installs executables to <prefix>/bin.
function(sngnn2d_install_programs)
  install(TARGETS ${ARGN} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()
