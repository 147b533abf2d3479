# sngnn2d::component: the engine as a Fast DDS component (library) and sngnn2d_node (executable).
# Depends on the engine and the adapters (Nav2 values, OccupancyGrid order), never on training.
if(NOT SNGNN2D_BUILD_COMPONENT)
  return()
endif()

find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

# The IDL packages are generated under <build>/idl (target sngnn2d::idl).
add_subdirectory(${PROJECT_SOURCE_DIR}/idl ${PROJECT_BINARY_DIR}/idl)

# The QoS profiles shipped with the node (its default when no --qos is given).
set(SNGNN2D_QOS_FILE ${PROJECT_SOURCE_DIR}/qos/sngnn2d_qos.xml CACHE INTERNAL "Shipped QoS profiles")

if(NOT TARGET sngnn2d::adapters)
  message(FATAL_ERROR "sngnn2d::component needs sngnn2d::adapters (SNGNN2D_BUILD_ADAPTERS=ON)")
endif()

add_library(sngnn2d_component
  src/logger.cpp
  src/dds_ptr.cpp
  src/config.cpp
  src/qos.cpp
  src/stats.cpp
  src/messages.cpp
  src/component.cpp
  src/component_worker.cpp
  src/component_status.cpp
  src/costmap_client.cpp
)
add_library(sngnn2d::component ALIAS sngnn2d_component)
target_include_directories(sngnn2d_component PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(sngnn2d_component PUBLIC cxx_std_20)
target_link_libraries(sngnn2d_component
  PUBLIC sngnn2d::engine sngnn2d::idl fastrtps fastcdr Threads::Threads
  PRIVATE sngnn2d::adapters yaml-cpp sngnn2d_build_flags)
set_target_properties(sngnn2d_component PROPERTIES POSITION_INDEPENDENT_CODE ON)

target_compile_definitions(sngnn2d_component PRIVATE SNGNN2D_QOS_FILE="${SNGNN2D_QOS_FILE}"
                           SNGNN2D_INSTALL_PREFIX="${CMAKE_INSTALL_PREFIX}")

add_executable(sngnn2d_node src/node_main.cpp)
target_link_libraries(sngnn2d_node PRIVATE sngnn2d::component CLI11::CLI11 sngnn2d_build_flags)

install(TARGETS sngnn2d_node sngnn2d_component RUNTIME DESTINATION bin ARCHIVE DESTINATION lib
        LIBRARY DESTINATION lib)
install(FILES ${SNGNN2D_QOS_FILE} DESTINATION share/sngnn2d/qos)
