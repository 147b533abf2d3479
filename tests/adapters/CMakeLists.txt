# Tests of sngnn2d::adapters: one executable per unit (docs/adapters.md lists what each checks).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)

sngnn2d_add_test(test_cost_values SOURCES test_cost_values.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_grid SOURCES test_grid.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_costmap SOURCES test_costmap.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_occupancy_grid SOURCES test_occupancy_grid.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_world SOURCES test_world.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_rolling_map SOURCES test_rolling_map.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_map_files SOURCES test_map_files.cpp LIBS sngnn2d::adapters)
# The image tests decode with OpenCV as an independent reader of our hand-written files.
sngnn2d_add_test(test_image_files SOURCES test_image_files.cpp
                 LIBS sngnn2d::adapters opencv_core opencv_imgcodecs)
sngnn2d_add_test(test_render SOURCES test_render.cpp LIBS sngnn2d::adapters opencv_core opencv_imgcodecs)
sngnn2d_add_test(test_planner_grid SOURCES test_planner_grid.cpp LIBS sngnn2d::adapters)
# Inputs from a ROS 2 robot (adapters/include/sngnn2d/adapters/inputs/), no DDS.
sngnn2d_add_test(test_tf_buffer SOURCES test_tf_buffer.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_map_walls SOURCES test_map_walls.cpp LIBS sngnn2d::adapters)
sngnn2d_add_test(test_headings SOURCES test_headings.cpp LIBS sngnn2d::adapters)
