// The robot's (and the walking humans') planner grids in the world frame, built with the adapters.
//
//   geometry   = plannerGeometry(room, 0.1)                 // room bounding box + margin
//   placed     = adapters::placeInWorld(cost, robot_pose, geometry)   // social cost, NaN beyond 4
//   m grid       = adapters::makePlannerGrid(placed, scene, robot_pose, {inflation, ..., unknown
//   0}) traversal  = grid.traversal with object footprints (inflated) set to +inf  (addObstacles)
//   path       = planPath(traversal, geometry, from, to, {social_weight, resolution})
//
// Walls and the outside of the room are lethal and inflated (adapters::makePlannerGrid); object
// footprints are lethal too (the robot's sensors see them as obstacles). Social cost is only ever
// a weight on distance, never lethal.
#pragma once

#include <optional>
#include <vector>

#include "sngnn2d/adapters/grid.hpp"
#include "sngnn2d/sim/astar.hpp"
#include "sngnn2d/sim/world.hpp"

namespace sngnn2d::sim {

/// An axis-aligned grid over the room's bounding box plus `margin_m` on every side.
/// @param resolution_m  [m/cell], > 0.
adapters::GridGeometry plannerGeometry(const std::vector<Point2>& room, double resolution_m,
                                       double margin_m = 0.5);

/// Sets traversal to +infinity on every cell whose centre is within `inflation_m` of an object's
/// footprint (inside it included).
void addObstacles(adapters::GridF& traversal, const adapters::GridGeometry& geometry,
                  const std::vector<SimObject>& objects, double inflation_m);

/// Walls (lethal, outside lethal, inflated by `inflation_m`) and objects, no social cost: what the
/// walking humans plan on and what the generator checks reachability on.
adapters::GridF staticTraversal(const std::vector<Point2>& room,
                                const std::vector<SimObject>& objects,
                                const adapters::GridGeometry& geometry, double inflation_m);

/// A* from world point `from` to world point `to` on `traversal` (astar.hpp). A start or goal
/// cell that is not passable is replaced by the nearest passable cell within
/// `snap_radius_m`. Returns the path as world points: `from`, the cell centres after the first,
/// then `to` replacing the last centre; std::nullopt when there is no path.
std::optional<std::vector<Point2>> planPath(const adapters::GridF& traversal,
                                            const adapters::GridGeometry& geometry,
                                            const Point2& from, const Point2& to,
                                            const AStarOptions& options,
                                            double snap_radius_m = 0.6);

}  // namespace sngnn2d::sim
