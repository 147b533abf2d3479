# sngnn2d::adapters: the engine's robot-centred map -> planner grids (Nav2 costmap values,
# OccupancyGrid, world-frame placement, rolling map, planner grid), map files and images; and the
# DDS-free inputs from a ROS 2 robot (inputs/: TF buffer, walls from the static map, headings).
# OpenCV and yaml-cpp stay private: the public headers use Eigen and the standard library only.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)

sngnn2d_add_library(NAME adapters
  PUBLIC_DEPS sngnn2d::engine
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp
  SOURCES
  src/grid.cpp
  src/costmap.cpp
  src/world.cpp
  src/rolling_map.cpp
  src/map_files.cpp
  src/image_files.cpp
  src/render.cpp
  src/planner_grid.cpp
  src/pgm.cpp
  src/inputs/tf_buffer.cpp
  src/inputs/map_walls.cpp
  src/inputs/headings.cpp
)
