// The DDS-free inputs from a ROS 2 robot (docs/adapters.md, "Inputs from a ROS 2 robot: TF,
// static map, headings"): what the component needs to assemble a robot-frame Scene from
// people_msgs/People, tf2_msgs/TFMessage and nav_msgs/OccupancyGrid.
#pragma once

#include "sngnn2d/adapters/inputs/headings.hpp"   // HeadingTracker: headings for people_msgs
#include "sngnn2d/adapters/inputs/map_walls.hpp"  // MapWalls: the room polygon from the map
#include "sngnn2d/adapters/inputs/tf_buffer.hpp"  // TfBuffer: /tf, /tf_static and lookups
