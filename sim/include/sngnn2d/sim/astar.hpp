// Minimum-cost paths on an 8-connected grid (A* with the octile heuristic).
//
// The grid is a planner grid in the adapters' order (docs/conventions.md, "Planner grids"):
// traversal(j, i) is the cost of cell (i, j), i along +x, j along +y. A cell is passable when its
// traversal value is finite; +infinity (what sngnn2d::adapters::PlannerGrid::traversal holds on
// walls and their inflation) is lethal and never entered. Moving between neighbouring cells a and
// b costs
//
//     resolution * L * (1 + social_weight * (c(a) + c(b)) / 2)
//
// with L = 1 for a side step and sqrt(2) for a diagonal one, c the traversal value (social cost,
// >= 0). With c = 0 everywhere the result is the shortest 8-connected path. A diagonal step is
// allowed only when both side neighbours it passes between are passable, so a path never squeezes
// between two lethal cells that touch at a corner.
//
// The octile distance times resolution never exceeds the true remaining cost (costs are >= the
// step length), so the heuristic is admissible and consistent and the path is optimal.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sngnn2d/adapters/grid.hpp"

namespace sngnn2d::sim {

/// How the planner turns a cell's social cost c in [0, 1] into the c of the step cost above
/// (NavOptions::cost_mapping; docs/navigation.md, "Step-cost mappings"). The floor and the
/// exponential curve are the adapters' CostMapping (adapters/costmap.hpp) without its rounding to
/// Nav2's 0..252 values, so they mean what a Nav2 user configures there:
///   Linear       m(c) = c                                   (the default; bit-for-bit today's)
///   Power        m(c) = c^p                                 (p = parameter, in (0, 20])
///   Floor        m(c) = max(0, (c - f) / (1 - f))           (f = parameter, in [0, 1); the
///                                                            adapters' `floor` with the linear
///                                                            curve)
///   Exponential  m(c) = (exp(k c) - 1) / (exp(k) - 1)       (k = parameter, in (0, 50]; the
///                                                            adapters' exponential curve,
///                                                            (exp(-k (1 - c)) - exp(-k)) /
///                                                            (1 - exp(-k)), the same function)
/// Every mapping is non-decreasing with m(0) = 0 and m(1) = 1, so the heuristic stays admissible.
struct StepCostMapping {
  enum class Kind : std::uint8_t { Linear, Power, Floor, Exponential };
  Kind kind = Kind::Linear;
  double parameter = 0.0;  ///< p, f or k above; ignored by Linear

  /// @throws ConfigError naming the field and value, e.g.
  ///         "StepCostMapping::validate: power = -1 must be finite and in (0, 20]".
  void validate() const;
  /// m(c) for c in [0, 1] (values outside are clamped); +infinity (lethal) stays +infinity.
  /// Assumes validate() passed.
  double apply(double c) const;
  /// "linear", "power:2", "floor:0.2", "exp:3" (what parse reads).
  std::string text() const;
  /// "linear", "power:P", "floor:F", "exp:K".
  /// @throws ConfigError for another form or an invalid parameter (the message names the text).
  static StepCostMapping parse(const std::string& text);
};

struct AStarOptions {
  /// w in the step cost above [1]; finite, >= 0.
  double social_weight = 0.0;
  /// Side of a cell [m/cell]; finite, > 0. Only scales the returned cost.
  double resolution = 1.0;
};

/// A path from the start cell to the goal cell, both included, as (i, j) cells.
struct GridPath {
  std::vector<Eigen::Vector2i> cells;
  double cost = 0.0;  ///< sum of the step costs above [m, weighted]
};

/// The minimum-cost path from `start` to `goal` on `traversal`, or std::nullopt when the start or
/// the goal is outside the grid or lethal, or when no path exists. start == goal gives a one-cell
/// path of cost 0.
/// @throws sngnn2d::ConfigError when the options are not finite or out of range, or a traversal
///         value is negative or NaN (checked lazily, on the cells the search reaches).
std::optional<GridPath> astar(const adapters::GridF& traversal, const Eigen::Vector2i& start,
                              const Eigen::Vector2i& goal, const AStarOptions& options = {});

/// The passable cell nearest to `cell` (Euclidean, in cells) within `max_radius_cells`, or
/// std::nullopt. Used to leave an inflated zone the robot has drifted into.
std::optional<Eigen::Vector2i> nearestPassableCell(const adapters::GridF& traversal,
                                                   const Eigen::Vector2i& cell,
                                                   int max_radius_cells);

}  // namespace sngnn2d::sim
