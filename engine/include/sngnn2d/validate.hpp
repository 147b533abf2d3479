// Validation of scenes at the boundary. Every input size has a documented maximum, checked
// before any allocation that depends on it (docs/robustness.md lists them).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "sngnn2d/base/geometry.hpp"  // signedArea
#include "sngnn2d/scene.hpp"

namespace sngnn2d {

/// Limits a scene must respect. The defaults are generous for a room around one robot.
struct SceneLimits {
  std::size_t max_humans = 64;
  std::size_t max_objects = 64;
  std::size_t max_room_points = 256;
  std::size_t max_interactions = 512;
  std::size_t max_identifier_length = 256;
  /// Coordinates (humans, objects, room points) farther than this from the robot are absurd [m].
  double max_abs_coordinate_m = 100.0;
  /// Speeds above this are absurd [m/s].
  double max_speed_mps = 20.0;
  /// Polygons whose area is below this are degenerate [m^2].
  double min_room_area_m2 = 1e-4;
};

/// Checks a scene against `limits`.
/// Rejects: non-finite numbers; coordinates beyond max_abs_coordinate_m; more entities than the
/// limits; duplicate ids (humans and objects share one id space); interactions naming an unknown
/// id or the same id twice, or linking two objects; a room with 1 or 2 points (fewer than 3), or
/// with zero area (below min_room_area_m2). An empty room is allowed (no walls known). A score, if
/// present, must lie in [0, 100].
/// @throws InvalidSceneError whose message names the function, the field and the value, e.g.
///         "validateScene: humans[2].x = nan is not finite".
void validateScene(const Scene& scene, const SceneLimits& limits = {});

/// Same checks without throwing: the error message, or std::nullopt when the scene is valid.
std::optional<std::string> checkScene(const Scene& scene, const SceneLimits& limits = {});

}  // namespace sngnn2d
