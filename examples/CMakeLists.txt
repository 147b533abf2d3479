# Examples of the component: scene_player (scenes in), costmap_viewer (maps out as PNG),
# embed_component (the component inside an application's own participant). A README each.
# Added with SNGNN2D_BUILD_EXAMPLES (needs SNGNN2D_BUILD_COMPONENT). find_package_consumer/ is
# not part of this build: it is an out-of-tree project built against an installed sngnn2d
# (tests/install/).
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 QUIET COMPONENTS core highgui imgcodecs)

add_executable(scene_player scene_player/main.cpp)
target_link_libraries(scene_player PRIVATE sngnn2d::component CLI11::CLI11 sngnn2d_build_flags)
# The scenario generator is optional: the example uses it when the training library is built.
if(TARGET sngnn2d_training)
  target_link_libraries(scene_player PRIVATE sngnn2d::training)
  target_compile_definitions(scene_player PRIVATE SNGNN2D_HAVE_TRAINING=1)
endif()

add_executable(costmap_viewer costmap_viewer/main.cpp)
target_link_libraries(costmap_viewer PRIVATE sngnn2d::component sngnn2d::adapters CLI11::CLI11
                      sngnn2d_build_flags)
if(OpenCV_FOUND AND TARGET opencv_highgui)
  target_link_libraries(costmap_viewer PRIVATE opencv_core opencv_highgui opencv_imgcodecs)
  target_compile_definitions(costmap_viewer PRIVATE SNGNN2D_HAVE_HIGHGUI=1)
endif()

add_executable(embed_component embed_component/main.cpp)
target_link_libraries(embed_component PRIVATE sngnn2d::component sngnn2d_build_flags)

# ros2_robot plays a ROS 2 robot (map, TF, people) from the simulator: only with the simulator.
if(TARGET sngnn2d_sim)
  add_executable(ros2_robot ros2_robot/main.cpp)
  target_link_libraries(ros2_robot PRIVATE sngnn2d::component sngnn2d::sim CLI11::CLI11
                        sngnn2d_build_flags)
  sngnn2d_install_programs(ros2_robot)
endif()

sngnn2d_install_programs(scene_player costmap_viewer embed_component)

# Their --help and bad-argument checks are in tests/component/CMakeLists.txt (after enable_testing).
