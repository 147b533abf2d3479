// Helpers of the tests that play a ROS 2 robot on the wire (test_ros2_inputs.cpp,
// test_ros2_world.cpp): stamps and TF messages.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "sngnn2d/base/geometry.hpp"
#include "sngnn2d/component/messages.hpp"

namespace sngnn2d::test {

/// A builtin_interfaces/Time of `ns` nanoseconds since the epoch.
inline builtin_interfaces::msg::dds_::Time_ timeOf(std::int64_t ns) {
  builtin_interfaces::msg::dds_::Time_ t;
  t.sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
  return t;
}

/// The wall clock now [ns since the epoch], what a ROS 2 publisher stamps.
inline std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// The planar pose of `child` in `parent` at `stamp_ns` as a geometry_msgs/TransformStamped.
inline component::geo::TransformStamped_ transform(const std::string& parent,
                                                   const std::string& child, const Pose2D& pose,
                                                   std::int64_t stamp_ns) {
  component::geo::TransformStamped_ t;
  t.header().frame_id(parent);
  t.header().stamp(timeOf(stamp_ns));
  t.child_frame_id(child);
  t.transform().translation().x(pose.x);
  t.transform().translation().y(pose.y);
  t.transform().rotation(component::quaternionFromYaw(pose.yaw));
  return t;
}

}  // namespace sngnn2d::test
