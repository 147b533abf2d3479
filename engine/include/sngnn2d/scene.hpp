// The scene the engine turns into a map: what is around the robot, in the robot frame.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sngnn2d/types.hpp"

namespace sngnn2d {

/// Entity identifier. Humans and objects share one id space within a scene.
using EntityId = std::int32_t;

/// A person. Position [m] and heading [rad] in the robot frame (REP 103).
struct Human {
  EntityId id = 0;
  double x = 0.0;    ///< [m] forward of the robot
  double y = 0.0;    ///< [m] left of the robot
  double yaw = 0.0;  ///< [rad] heading, counter-clockwise from +x
  double vx = 0.0;   ///< [m/s] velocity, robot frame (velocity-aware models, the rollout)
  double vy = 0.0;   ///< [m/s]
};

/// An object people may interact with (table, plant, laptop, ...).
struct Object {
  EntityId id = 0;
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double yaw = 0.0;  ///< [rad]
};

/// An interaction between two entities: human-human or human-object. Undirected in meaning:
/// {a, b} and {b, a} are the same interaction (SocNav1 lists human-human links both ways).
struct Interaction {
  EntityId a = 0;
  EntityId b = 0;
};

/// Everything the engine needs about one moment around one robot. The robot is at the origin
/// facing +x.
struct Scene {
  /// Free-form name (SocNav1 `identifier`); used for file names, never for inference.
  std::string identifier;
  std::vector<Human> humans;
  std::vector<Object> objects;
  /// Room wall polygon [m], implicitly closed: the last vertex connects back to the first and is
  /// not repeated. Either winding. Empty means "no walls known".
  std::vector<Point2> room;
  std::vector<Interaction> interactions;
  /// SocNav1 human rating in [0, 100] when the scene comes from a rated dataset.
  std::optional<double> score;
};

}  // namespace sngnn2d
