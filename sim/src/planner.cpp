#include "sngnn2d/sim/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sngnn2d/adapters/planner_grid.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::sim {

adapters::GridGeometry plannerGeometry(const std::vector<Point2>& room, double resolution_m,
                                       double margin_m) {
  if (room.empty()) throw ConfigError("plannerGeometry: the room has no points");
  check::positive(resolution_m, "plannerGeometry", "resolution_m");
  Point2 lo = room.front();
  Point2 hi = room.front();
  for (const Point2& p : room) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  adapters::GridGeometry g;
  g.resolution = resolution_m;
  g.origin_x = lo.x() - margin_m;
  g.origin_y = lo.y() - margin_m;
  g.width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2.0 * margin_m) / resolution_m));
  g.height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2.0 * margin_m) / resolution_m));
  g.validate("plannerGeometry");
  return g;
}

void addObstacles(adapters::GridF& traversal, const adapters::GridGeometry& geometry,
                  const std::vector<SimObject>& objects, double inflation_m) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (const SimObject& o : objects) {
    const std::vector<Point2> fp = o.footprint();
    const double reach = o.boundingRadius() + inflation_m;
    const int i0 =
        std::max(0, static_cast<int>(std::floor((o.position.x() - reach - geometry.origin_x) /
                                                geometry.resolution)));
    const int i1 =
        std::min(geometry.width - 1,
                 static_cast<int>(std::ceil((o.position.x() + reach - geometry.origin_x) /
                                            geometry.resolution)));
    const int j0 =
        std::max(0, static_cast<int>(std::floor((o.position.y() - reach - geometry.origin_y) /
                                                geometry.resolution)));
    const int j1 =
        std::min(geometry.height - 1,
                 static_cast<int>(std::ceil((o.position.y() + reach - geometry.origin_y) /
                                            geometry.resolution)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const Point2 c(geometry.cellCentreX(i), geometry.cellCentreY(j));
        if (distanceToPolygonArea(c, fp) <= inflation_m) traversal(j, i) = kInf;
      }
    }
  }
}

adapters::GridF staticTraversal(const std::vector<Point2>& room,
                                const std::vector<SimObject>& objects,
                                const adapters::GridGeometry& geometry, double inflation_m) {
  adapters::CostGrid zero;
  zero.geometry = geometry;
  zero.cost = adapters::GridF::Zero(geometry.height, geometry.width);
  Scene scene;
  scene.room.assign(room.begin(), room.end());
  adapters::PlannerGridOptions po;
  po.inflation_radius_m = inflation_m;
  po.outside_room_lethal = true;
  po.unknown_cost = 0.0F;
  adapters::PlannerGrid pg = adapters::makePlannerGrid(zero, scene, adapters::Pose2D{}, po);
  addObstacles(pg.traversal, geometry, objects, inflation_m);
  return std::move(pg.traversal);
}

std::optional<std::vector<Point2>> planPath(const adapters::GridF& traversal,
                                            const adapters::GridGeometry& geometry,
                                            const Point2& from, const Point2& to,
                                            const AStarOptions& options, double snap_radius_m) {
  const auto from_cell = geometry.cellAt(from.x(), from.y());
  const auto to_cell = geometry.cellAt(to.x(), to.y());
  if (!from_cell || !to_cell) return std::nullopt;
  const int snap = std::max(0, static_cast<int>(std::round(snap_radius_m / geometry.resolution)));
  const auto s = nearestPassableCell(traversal, *from_cell, snap);
  const auto t = nearestPassableCell(traversal, *to_cell, snap);
  if (!s || !t) return std::nullopt;
  const auto path = astar(traversal, *s, *t, options);
  if (!path) return std::nullopt;
  std::vector<Point2> points;
  points.reserve(path->cells.size() + 1);
  points.push_back(from);
  for (std::size_t k = 1; k + 1 < path->cells.size(); ++k) {
    const Eigen::Vector2i& c = path->cells[k];
    points.emplace_back(geometry.cellCentreX(c.x()), geometry.cellCentreY(c.y()));
  }
  points.push_back(to);
  return points;
}

}  // namespace sngnn2d::sim
