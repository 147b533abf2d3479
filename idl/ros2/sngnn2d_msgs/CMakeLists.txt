# Built by colcon in a ROS 2 workspace, not by sngnn2d's own build.
cmake_minimum_required(VERSION 3.8)
project(sngnn2d_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Human.msg"
  "msg/Object.msg"
  "msg/Interaction.msg"
  "msg/Scene.msg"
  "msg/CostMapInfo.msg"
  "msg/ModelInfo.msg"
  "msg/MapTiming.msg"
  "msg/CostMap.msg"
  "msg/Status.msg"
  "msg/FleetMember.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
