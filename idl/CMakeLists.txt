# IDL types: fastddsgen (Debian's 2.3) generates C++ into the build tree at build time; nothing
# generated is committed. One folder per IDL package, each generated on its own (fastddsgen -d needs
# an existing folder, and what it generates for an included IDL is dropped here: every package is
# compiled once, in its own target). No -typeobject: Cyclone DDS then rejects discovery.
# Generated code is compiled without sngnn2d_build_flags (no -Werror on code we do not write), and
# its include folders are SYSTEM so that its warnings do not leak into our targets either.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(SNGNN2D_FASTDDSGEN fastddsgen REQUIRED)

set(SNGNN2D_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "Source folder of the IDL packages")

# sngnn2d_idl_package(<package> [DEPENDS <package>...])
# Generates idl/<package>/<package>.idl into <build>/idl/<package>/ and builds target
# sngnn2d_idl_<package>. DEPENDS lists every package the IDL includes, directly or not.
function(sngnn2d_idl_package pkg)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${pkg}/${pkg}.idl)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${pkg})
  set(outputs ${out}/${pkg}.h ${out}/${pkg}.cxx ${out}/${pkg}PubSubTypes.h ${out}/${pkg}PubSubTypes.cxx)
  set(includes "")
  set(dep_idls "")
  set(strays "")
  foreach(dep IN LISTS ARG_DEPENDS)
    list(APPEND includes -I ${CMAKE_CURRENT_SOURCE_DIR}/${dep})
    list(APPEND dep_idls ${CMAKE_CURRENT_SOURCE_DIR}/${dep}/${dep}.idl)
    list(APPEND strays ${out}/${dep}.h ${out}/${dep}.cxx ${out}/${dep}PubSubTypes.h ${out}/${dep}PubSubTypes.cxx)
  endforeach()
  # fastddsgen also writes the packages it includes; those are built by their own targets.
  set(remove_strays "")
  if(strays)
    set(remove_strays COMMAND ${CMAKE_COMMAND} -E rm -f ${strays})
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}/tmp
    # -t: its preprocessor's temporary files stay in the build tree, not in /tmp
    COMMAND ${SNGNN2D_FASTDDSGEN} -replace -t ${out}/tmp ${includes} -d ${out} ${idl}
    ${remove_strays}
    DEPENDS ${idl} ${dep_idls}
    COMMENT "fastddsgen ${pkg}.idl"
    VERBATIM)
  add_library(sngnn2d_idl_${pkg} STATIC ${out}/${pkg}.cxx ${out}/${pkg}PubSubTypes.cxx)
  add_library(sngnn2d::idl_${pkg} ALIAS sngnn2d_idl_${pkg})
  target_include_directories(sngnn2d_idl_${pkg} SYSTEM PUBLIC $<BUILD_INTERFACE:${out}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/sngnn2d/idl/${pkg}>)
  target_compile_features(sngnn2d_idl_${pkg} PUBLIC cxx_std_11)
  target_compile_options(sngnn2d_idl_${pkg} PRIVATE -w)
  set_target_properties(sngnn2d_idl_${pkg} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        EXPORT_NAME idl_${pkg})
  target_link_libraries(sngnn2d_idl_${pkg} PUBLIC fastrtps fastcdr)
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(sngnn2d_idl_${pkg} PUBLIC sngnn2d_idl_${dep})
  endforeach()
  # Installed as sngnn2d::idl_<package>, its headers in <includedir>/sngnn2d/idl/<package>/.
  install(TARGETS sngnn2d_idl_${pkg} EXPORT sngnn2dTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${out}/${pkg}.h ${out}/${pkg}PubSubTypes.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sngnn2d/idl/${pkg})
endfunction()

sngnn2d_idl_package(builtin_interfaces)
sngnn2d_idl_package(std_msgs DEPENDS builtin_interfaces)
sngnn2d_idl_package(geometry_msgs DEPENDS builtin_interfaces std_msgs)
sngnn2d_idl_package(nav_msgs DEPENDS builtin_interfaces std_msgs geometry_msgs)
sngnn2d_idl_package(tf2_msgs DEPENDS builtin_interfaces std_msgs geometry_msgs)
sngnn2d_idl_package(people_msgs DEPENDS builtin_interfaces std_msgs geometry_msgs)
sngnn2d_idl_package(sngnn2d_msgs DEPENDS builtin_interfaces std_msgs geometry_msgs)

# Everything the component speaks: target sngnn2d::idl.
add_library(sngnn2d_idl INTERFACE)
add_library(sngnn2d::idl ALIAS sngnn2d_idl)
target_link_libraries(sngnn2d_idl INTERFACE sngnn2d_idl_sngnn2d_msgs sngnn2d_idl_nav_msgs
                      sngnn2d_idl_tf2_msgs sngnn2d_idl_people_msgs)
set_target_properties(sngnn2d_idl PROPERTIES EXPORT_NAME idl)
install(TARGETS sngnn2d_idl EXPORT sngnn2dTargets)
