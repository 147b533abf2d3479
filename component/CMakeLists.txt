# sngnn2d::component: the engine as a Fast DDS component (library) and sngnn2d_node (executable).
# Depends on the engine and the adapters (Nav2 values, OccupancyGrid order), never on training.
# The top-level CMakeLists.txt adds this folder only with SNGNN2D_BUILD_COMPONENT (which needs
# SNGNN2D_BUILD_ADAPTERS).
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

# The IDL packages are generated under <build>/idl (target sngnn2d::idl).
add_subdirectory(${PROJECT_SOURCE_DIR}/idl ${PROJECT_BINARY_DIR}/idl)

# The QoS profiles shipped with the node (its default when no --qos is given); installed to
# <prefix>/share/sngnn2d/qos/, found at run time by shippedQosFile() (docs/qos.md).
set(SNGNN2D_QOS_FILE ${PROJECT_SOURCE_DIR}/qos/sngnn2d_qos.xml CACHE INTERNAL "Shipped QoS profiles")

sngnn2d_add_library(NAME component
  PUBLIC_DEPS sngnn2d::engine sngnn2d::idl fastrtps fastcdr Threads::Threads
  PRIVATE_DEPS sngnn2d::adapters yaml-cpp
  SOURCES
  src/logger.cpp
  src/dds_ptr.cpp
  src/config.cpp
  src/qos.cpp
  src/stats.cpp
  src/messages.cpp
  src/component.cpp
  src/component_worker.cpp
  src/component_status.cpp
  src/component_fleet.cpp
  src/fleet.cpp
  src/costmap_client.cpp
  src/ros2_inputs.cpp
)
# Where shippedQosFile() looks (component/src/qos.cpp, docs/qos.md): the source tree's file for
# programs of this build tree, then <bindir>/../share/sngnn2d/qos/ next to the running program,
# then this configuration's install prefix. Only qos.cpp is compiled with them.
file(RELATIVE_PATH qos_from_bindir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SNGNN2D_INSTALL_QOSDIR}/sngnn2d_qos.xml)
set_property(SOURCE src/qos.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  SNGNN2D_QOS_FILE="${SNGNN2D_QOS_FILE}"
  SNGNN2D_BUILD_TREE="${PROJECT_BINARY_DIR}"
  SNGNN2D_QOS_FROM_BINDIR="${qos_from_bindir}"
  SNGNN2D_INSTALLED_QOS_FILE="${CMAKE_INSTALL_PREFIX}/${SNGNN2D_INSTALL_QOSDIR}/sngnn2d_qos.xml")

add_executable(sngnn2d_node src/node_main.cpp)
target_link_libraries(sngnn2d_node PRIVATE sngnn2d::component CLI11::CLI11 sngnn2d_build_flags)

sngnn2d_install_programs(sngnn2d_node)
install(FILES ${SNGNN2D_QOS_FILE} DESTINATION ${SNGNN2D_INSTALL_QOSDIR})
