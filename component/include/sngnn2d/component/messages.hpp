// The generated DDS types (fastddsgen, build tree) and conversions between them and the engine's.
//
// Incoming scenes: the robot's pose in header.frame_id is applied, so the engine always gets a
// robot-frame scene (docs/conventions.md): p_robot = R(-yaw) (p_frame - t), yaw_robot =
// yaw_frame - yaw, velocities rotated by R(-yaw). With the identity pose nothing changes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "nav_msgsPubSubTypes.h"
#include "sngnn2d/base/geometry.hpp"
#include "sngnn2d/component/keyed_types.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/validate.hpp"
#include "sngnn2d_msgs.h"
#include "sngnn2d_msgsPubSubTypes.h"
#include "std_msgs.h"

namespace sngnn2d::component {

namespace msg = ::sngnn2d_msgs::msg::dds_;
namespace nav = ::nav_msgs::msg::dds_;
namespace geo = ::geometry_msgs::msg::dds_;

/// Type names on the wire (ROS 2 rmw convention).
inline constexpr const char* kSceneTypeName = "sngnn2d_msgs::msg::dds_::Scene_";
inline constexpr const char* kKeyedSceneTypeName = "sngnn2d_msgs::msg::dds_::KeyedScene_";
inline constexpr const char* kCostMapTypeName = "sngnn2d_msgs::msg::dds_::CostMap_";
inline constexpr const char* kKeyedCostMapTypeName = "sngnn2d_msgs::msg::dds_::KeyedCostMap_";
inline constexpr const char* kStatusTypeName = "sngnn2d_msgs::msg::dds_::Status_";
inline constexpr const char* kOccupancyGridTypeName = "nav_msgs::msg::dds_::OccupancyGrid_";

/// A scene as received, converted to the robot frame, with what the answer has to echo.
struct SceneInput {
  std::string robot_id;
  builtin_interfaces::msg::dds_::Time_ stamp;
  std::string frame_id;
  std::uint32_t sequence_number = 0;
  geo::Pose_ robot_pose_msg;  ///< the pose as received (echoed in the map)
  Pose2D robot_pose;          ///< the same as x, y, yaw (base/geometry.hpp)
  Scene scene;                ///< robot frame
};

/// The wall-clock time now as a header stamp (what senders put in header.stamp).
builtin_interfaces::msg::dds_::Time_ stampNow();

/// Wall-clock age of a header stamp now [us]; std::nullopt for a zero stamp (not set).
std::optional<double> stampAgeUs(const builtin_interfaces::msg::dds_::Time_& stamp);

/// Yaw of a planar unit quaternion [rad].
/// @throws InvalidSceneError naming `field` when it is not finite, not of unit length (within
///         1e-3) or not a rotation about z.
double yawFromQuaternion(const geo::Quaternion_& q, const std::string& field);
geo::Quaternion_ quaternionFromYaw(double yaw);

/// Longest header.frame_id a scene may carry [bytes] (it is echoed in every map).
inline constexpr std::size_t kMaxFrameIdLength = 256;

/// Converts a received scene into the robot frame. Checks first, before copying anything, the
/// sizes against `limits` (humans, objects, walls.points, interactions) and header.frame_id against
/// kMaxFrameIdLength, then rejects what cannot be converted: a non-finite or non-planar pose, a
/// non-finite coordinate. Does not validate ranges or ids (call validateScene / checkScene after).
/// @throws InvalidSceneError naming the field and the value.
SceneInput sceneFromMsg(const msg::Scene_& in, const SceneLimits& limits = {});
SceneInput sceneFromMsg(const msg::KeyedScene_& in, const SceneLimits& limits = {});

/// Fills a scene message from a robot-frame engine scene (identity pose), for senders.
/// robot_id longer than kMaxRobotIdLength is rejected by the caller, not truncated here.
void sceneToMsg(const Scene& scene, msg::Scene_& out);
void sceneToMsg(const Scene& scene, msg::KeyedScene_& out);

/// What a map message says besides its cost values.
struct MapMeta {
  double graph_us = 0.0;
  double inference_us = 0.0;
  double scene_age_us = 0.0;
};

/// Fills a cost map message: header (stamp of the scene, frame robot_frame), robot id, info
/// (73 x 73, kCellSpacingM, origin = cell (0, 0)'s centre), robot pose, cost values in engine
/// cell order, model identity, timing.
/// @param cost kMapSize x kMapSize, cost in [0, 1].
void fillCostMap(const SceneInput& in, const MapF& cost, const ModelHeader& model,
                 const MapMeta& meta, const std::string& robot_frame, msg::CostMap_& out);
void fillCostMap(const SceneInput& in, const MapF& cost, const ModelHeader& model,
                 const MapMeta& meta, const std::string& robot_frame, msg::KeyedCostMap_& out);

/// The cost values of a map message as a kMapSize x kMapSize map (engine cell order).
/// @throws std::invalid_argument when width, height or the number of values is not 73 x 73.
MapF costFromMsg(const msg::CostMap_& in);
MapF costFromMsg(const msg::KeyedCostMap_& in);

/// The ROS 2 OccupancyGrid of a cost map (the adapters' Nav2 translation and cell reordering),
/// stamped with the scene's stamp, in robot_frame.
void fillOccupancyGrid(const MapF& cost, const builtin_interfaces::msg::dds_::Time_& stamp,
                       const std::string& robot_frame, nav::OccupancyGrid_& out);

}  // namespace sngnn2d::component
