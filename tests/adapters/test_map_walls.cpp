// Walls from the static map (inputs/map_walls.hpp): a room drawn into an OccupancyGrid comes back
// as its corners in the robot frame, whatever the map origin and the robot pose; unknown cells,
// open corridors, robots off the free space, the point bound, and engine validation.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "sngnn2d/adapters/inputs/map_walls.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/validate.hpp"

namespace ad = sngnn2d::adapters;
using ad::WallsOutcome;
using sngnn2d::Point2;
using sngnn2d::Pose2D;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRes = 0.05;

// A grid of `value` cells; `fill(gx, gy)` [m, along the grid's own axes from the origin corner]
// gives each cell's value from its centre, or nullopt to keep `value`.
ad::OccupancyGrid makeGrid(std::uint32_t width, std::uint32_t height, Pose2D origin,
                           std::int8_t value,
                           const std::function<std::optional<std::int8_t>(double, double)>& fill) {
  ad::OccupancyGrid g;
  g.frame_id = "map";
  g.resolution = kRes;
  g.width = width;
  g.height = height;
  g.origin = origin;
  g.data.assign(static_cast<std::size_t>(width) * height, value);
  for (std::uint32_t j = 0; j < height; ++j) {
    for (std::uint32_t i = 0; i < width; ++i) {
      if (auto v = fill((i + 0.5) * kRes, (j + 0.5) * kRes)) g.data[j * width + i] = *v;
    }
  }
  return g;
}

std::optional<std::int8_t> keep(double, double) {
  return std::nullopt;
}

// The room of the tests, in grid metres: free inside [2, 8] x [1, 5], 2-cell (0.1 m) walls just
// outside it, unknown beyond (as a SLAM map looks). Its true corners are the inner faces.
constexpr double kX0 = 2.0, kX1 = 8.0, kY0 = 1.0, kY1 = 5.0, kWall = 0.1;
std::optional<std::int8_t> room(double gx, double gy) {
  const bool inside = gx > kX0 && gx < kX1 && gy > kY0 && gy < kY1;
  const bool in_wall = gx > kX0 - kWall && gx < kX1 + kWall && gy > kY0 - kWall && gy < kY1 + kWall;
  if (inside) return std::int8_t{0};
  if (in_wall) return std::int8_t{100};
  return std::nullopt;  // unknown
}

// Grid metres -> map frame -> robot frame.
Point2 mapPoint(const Pose2D& origin, double gx, double gy) {
  return {origin.x + std::cos(origin.yaw) * gx - std::sin(origin.yaw) * gy,
          origin.y + std::sin(origin.yaw) * gx + std::cos(origin.yaw) * gy};
}
Point2 robotPoint(const Pose2D& robot, const Point2& p) {
  const Point2 d = p - Point2(robot.x, robot.y);
  return {std::cos(robot.yaw) * d.x() + std::sin(robot.yaw) * d.y(),
          -std::sin(robot.yaw) * d.x() + std::cos(robot.yaw) * d.y()};
}
Pose2D robotAt(const Pose2D& origin, double gx, double gy, double yaw_in_map) {
  const Point2 p = mapPoint(origin, gx, gy);
  return {p.x(), p.y(), yaw_in_map};
}

// Each expected point has a polygon vertex within `tol`, and each vertex is near an expected one.
void expectVerticesNear(const std::vector<Point2>& polygon, const std::vector<Point2>& expected,
                        double tol) {
  ASSERT_EQ(polygon.size(), expected.size());
  for (const Point2& e : expected) {
    double best = 1e9;
    for (const Point2& p : polygon) best = std::min(best, (p - e).norm());
    EXPECT_LE(best, tol) << "no vertex near (" << e.x() << ", " << e.y() << ")";
  }
}

void expectValidRoom(const std::vector<Point2>& polygon) {
  sngnn2d::Scene scene;
  scene.room = polygon;
  const auto error = sngnn2d::checkScene(scene);
  EXPECT_FALSE(error.has_value()) << *error;
}

}  // namespace

TEST(MapWalls, ARectangularRoomGivesItsCornersInTheRobotFrameWhateverTheMapOrigin) {
  const std::vector<Pose2D> origins{{0.0, 0.0, 0.0},
                                    {-12.3, 4.1, 0.0},
                                    {3.0, -7.0, 0.4},
                                    {0.0, 0.0, -2.0},
                                    {100.0, 50.0, kPi / 2}};
  for (const Pose2D& origin : origins) {
    const ad::MapWalls walls(makeGrid(220, 140, origin, -1, room));
    for (double yaw : {0.0, 0.7, -2.9}) {
      const Pose2D robot = robotAt(origin, 4.3, 2.2, yaw);  // inside, off-centre
      const ad::WallsResult w = walls.wallsAround(robot);
      SCOPED_TRACE("origin (" + std::to_string(origin.x) + ", " + std::to_string(origin.y) + ", " +
                   std::to_string(origin.yaw) + "), robot yaw " + std::to_string(yaw));
      EXPECT_EQ(w.outcome, WallsOutcome::Closed);
      std::vector<Point2> expected;
      for (auto [gx, gy] : {std::pair{kX0, kY0}, {kX1, kY0}, {kX1, kY1}, {kX0, kY1}}) {
        expected.push_back(robotPoint(robot, mapPoint(origin, gx, gy)));
      }
      expectVerticesNear(w.room, expected, kRes);   // within one cell
      EXPECT_GT(sngnn2d::signedArea(w.room), 0.0);  // counter-clockwise
      EXPECT_NEAR(sngnn2d::signedArea(w.room), 24.0, 0.05);
      expectValidRoom(w.room);
      EXPECT_EQ(w.region_cells, 120U * 80U);
    }
  }
}

TEST(MapWalls, TheRobotFrameIsReallyTheRobots) {
  // Robot at grid (5, 3) facing grid +y: the wall at gy = 5 is 2 m ahead, the one at gx = 2 is
  // 3 m to the robot's left (facing +y, the left is -x).
  const ad::MapWalls walls(makeGrid(220, 140, {}, -1, room));
  const ad::WallsResult w = walls.wallsAround({5.0, 3.0, kPi / 2});
  expectVerticesNear(w.room, {{2.0, 3.0}, {2.0, -3.0}, {-2.0, -3.0}, {-2.0, 3.0}}, kRes);
}

TEST(MapWalls, UnknownCellsAreNotWalls) {
  // An unexplored patch inside the room, touching the wall: the polygon does not change.
  auto patchy = [](double gx, double gy) -> std::optional<std::int8_t> {
    if (gx > 6.5 && gx < 8.0 && gy > 3.5 && gy < 5.0) return std::int8_t{-1};
    return room(gx, gy);
  };
  const ad::MapWalls walls(makeGrid(220, 140, {}, -1, patchy));
  const ad::WallsResult w = walls.wallsAround({4.0, 2.0, 0.0});
  EXPECT_EQ(w.outcome, WallsOutcome::Closed);
  expectVerticesNear(w.room, {{-2.0, -1.0}, {4.0, -1.0}, {4.0, 3.0}, {-2.0, 3.0}}, kRes);

  // A 1 m gap in the right-hand wall (gx = 8) opens onto unknown space: the region runs out to
  // the window's edge (5 m to each side of the robot at (4, 2), facing +x: up to gx = 9).
  auto door = [](double gx, double gy) -> std::optional<std::int8_t> {
    if (gx >= 7.9 && gx < 8.2 && gy > 2.0 && gy < 3.0) return std::int8_t{-1};
    return room(gx, gy);
  };
  const ad::MapWalls open(makeGrid(220, 140, {}, -1, door));
  const ad::WallsResult o = open.wallsAround({4.0, 2.0, 0.0});
  EXPECT_EQ(o.outcome, WallsOutcome::OpenToWindow);
  double max_x = -1e9;
  for (const Point2& p : o.room) max_x = std::max(max_x, p.x());
  EXPECT_NEAR(max_x, 5.0, 1.5 * kRes);  // the window's edge, 5 m ahead
  EXPECT_GT(sngnn2d::signedArea(o.room), 24.0);
  expectValidRoom(o.room);
}

TEST(MapWalls, AnOpenCorridorFollowsTheWindowEdge) {
  // A corridor along grid x, 2 m wide (walls at gy = 4 and gy = 6), much longer than the window.
  auto corridor = [](double, double gy) -> std::optional<std::int8_t> {
    if (gy > 4.0 && gy < 6.0) return std::int8_t{0};
    if (gy > 3.9 && gy < 6.1) return std::int8_t{100};
    return std::nullopt;
  };
  const ad::MapWalls walls(makeGrid(600, 200, {}, -1, corridor));
  const ad::WallsResult w = walls.wallsAround({15.0, 5.0, 0.0});
  EXPECT_EQ(w.outcome, WallsOutcome::OpenToWindow);
  // The 10 m window cuts it at 5 m ahead and behind: a 10 m x 2 m rectangle.
  expectVerticesNear(w.room, {{-5.0, -1.0}, {5.0, -1.0}, {5.0, 1.0}, {-5.0, 1.0}}, 1.5 * kRes);
  // A narrower window cuts it shorter.
  ad::MapWallsOptions o;
  o.window_m = 6.0;
  const ad::WallsResult narrow =
      ad::MapWalls(makeGrid(600, 200, {}, -1, corridor), o).wallsAround({15.0, 5.0, 0.0});
  expectVerticesNear(narrow.room, {{-3.0, -1.0}, {3.0, -1.0}, {3.0, 1.0}, {-3.0, 1.0}}, 1.5 * kRes);
}

TEST(MapWalls, ClutterInsideTheRoomIsLeftOut) {
  // A 1 m x 1 m table in the middle of the room: a hole, not part of the outline.
  auto furnished = [](double gx, double gy) -> std::optional<std::int8_t> {
    if (gx > 5.5 && gx < 6.5 && gy > 2.5 && gy < 3.5) return std::int8_t{100};
    return room(gx, gy);
  };
  const ad::MapWalls walls(makeGrid(220, 140, {}, -1, furnished));
  const ad::WallsResult w = walls.wallsAround({4.0, 2.0, 0.0});
  EXPECT_EQ(w.outcome, WallsOutcome::Closed);
  expectVerticesNear(w.room, {{-2.0, -1.0}, {4.0, -1.0}, {4.0, 3.0}, {-2.0, 3.0}}, kRes);
}

TEST(MapWalls, RobotOutsideAnyFreeRegion) {
  const ad::MapWalls walls(makeGrid(220, 140, {}, -1, room));
  // In the unknown space outside the building: passable, but no free cell in reach.
  const ad::WallsResult outside = walls.wallsAround({10.5, 6.5, 0.0});
  EXPECT_EQ(outside.outcome, WallsOutcome::NoKnownFreeSpace);
  EXPECT_TRUE(outside.room.empty());
  // Off the grid altogether.
  EXPECT_EQ(walls.wallsAround({-40.0, 30.0, 1.0}).outcome, WallsOutcome::NoKnownFreeSpace);
  // Inside a wall: the nearest free cell (within 0.5 m) seeds the room, even when the unknown
  // space beyond the wall is nearer (0.035 m here, the room 0.115 m).
  // (In the bottom wall, so that the whole room lies within the 10 m window.)
  for (double y : {kY0 - 0.05, kY0 - 0.09}) {
    const ad::WallsResult in_wall = walls.wallsAround({4.3, y, 0.0});
    EXPECT_EQ(in_wall.outcome, WallsOutcome::Closed) << y;
    EXPECT_NEAR(sngnn2d::signedArea(in_wall.room), 24.0, 0.05) << y;
  }
  // A wall cell with only unknown space near (the outer face of a building): seeded there.
  auto shell = [](double gx, double gy) -> std::optional<std::int8_t> {
    if (gx > 1.0 && gx < 9.0 && gy > 0.5 && gy < 5.5) return std::int8_t{100};
    return std::nullopt;
  };
  EXPECT_EQ(ad::MapWalls(makeGrid(220, 140, {}, -1, shell)).wallsAround({1.02, 3.0, 0.0}).outcome,
            WallsOutcome::NoKnownFreeSpace);
  // Deep inside a solid block, more than 0.5 m from anything passable.
  auto block = [](double gx, double gy) -> std::optional<std::int8_t> {
    if (gx > 3.0 && gx < 5.0 && gy > 2.0 && gy < 4.0) return std::int8_t{100};
    return room(gx, gy);
  };
  const ad::MapWalls solid(makeGrid(220, 140, {}, -1, block));
  const ad::WallsResult stuck = solid.wallsAround({4.0, 3.0, 0.0});
  EXPECT_EQ(stuck.outcome, WallsOutcome::RobotInObstacle);
  EXPECT_TRUE(stuck.room.empty());
  // With no search at all, even the wall cell gives no room.
  ad::MapWallsOptions none;
  none.seed_search_radius_m = 0.0;
  EXPECT_EQ(ad::MapWalls(makeGrid(220, 140, {}, -1, room), none)
                .wallsAround({4.3, kY0 - 0.05, 0.0})
                .outcome,
            WallsOutcome::RobotInObstacle);
}

TEST(MapWalls, ThresholdsAreMapServers) {
  // Walls of value 64 are free space, 65 are walls; values above 100 count as walls, below -1
  // as unknown.
  for (std::int8_t wall : {std::int8_t{64}, std::int8_t{65}, std::int8_t{127}, std::int8_t{-7}}) {
    auto valued = [wall](double gx, double gy) -> std::optional<std::int8_t> {
      const auto v = room(gx, gy);
      if (v && *v == 100) return wall;
      if (!v) return std::int8_t{0};  // free all round, so that a non-wall opens the room
      return v;
    };
    const ad::MapWalls walls(makeGrid(220, 140, {}, -1, valued));
    const ad::WallsResult w = walls.wallsAround({4.0, 2.0, 0.0});
    const bool is_wall = wall >= 65;
    EXPECT_EQ(w.outcome, is_wall ? WallsOutcome::Closed : WallsOutcome::OpenToWindow) << int{wall};
  }
  ad::MapWallsOptions o;
  o.occupied_threshold = 50;
  const ad::MapWalls lower(makeGrid(10, 10, {}, 55, keep), o);
  EXPECT_EQ(lower.cellClass(3, 3), ad::MapWalls::kOccupied);
  EXPECT_EQ(lower.cellClass(-1, 3), ad::MapWalls::kUnknown);
}

TEST(MapWalls, PointCountIsBounded) {
  // A saw-toothed wall: 20 teeth 0.3 m deep along the bottom wall, some 40 extra vertices.
  auto saw = [](double gx, double gy) -> std::optional<std::int8_t> {
    if (gx > kX0 && gx < kX1 && gy > kY0 && gy < kY0 + 0.3 && std::fmod(gx - kX0, 0.3) < 0.15) {
      return std::int8_t{100};
    }
    return room(gx, gy);
  };
  const ad::WallsResult all =
      ad::MapWalls(makeGrid(220, 140, {}, -1, saw)).wallsAround({4, 3, 0.3});
  EXPECT_GE(all.room.size(), 40U);
  EXPECT_DOUBLE_EQ(all.tolerance_cells, 1.5);
  expectValidRoom(all.room);
  ad::MapWallsOptions o;
  o.max_points = 12;
  const ad::WallsResult few =
      ad::MapWalls(makeGrid(220, 140, {}, -1, saw), o).wallsAround({4, 3, 0.3});
  EXPECT_LE(few.room.size(), 12U);
  EXPECT_GE(few.room.size(), 3U);
  EXPECT_GT(few.tolerance_cells, 1.5);  // raised to meet the bound
  expectValidRoom(few.room);
}

TEST(MapWalls, EveryPoseGivesAValidRoomInsideTheWindow) {
  // A noisy room (speckles of occupied cells on the walls' inner faces, as a SLAM map has) with
  // an alcove; robots all over it at every heading.
  auto noisy = [](double gx, double gy) -> std::optional<std::int8_t> {
    const int hash = static_cast<int>(gx * 7919.0 + gy * 104729.0) % 13;
    const bool near_wall = gx < kX0 + 0.1 || gx > kX1 - 0.1 || gy < kY0 + 0.1 || gy > kY1 - 0.1;
    const bool alcove = gx > 4.0 && gx < 5.0 && gy >= kY1 - 0.2 && gy < kY1 + 1.0;
    if (alcove) return std::int8_t{0};
    if (gx > 3.9 && gx < 5.1 && gy >= kY1 && gy < kY1 + 1.1) return std::int8_t{100};
    const auto v = room(gx, gy);
    if (v && *v == 0 && near_wall && hash == 0) return std::int8_t{100};
    return v;
  };
  const ad::MapWalls walls(makeGrid(220, 160, {-3.0, 2.0, 0.3}, -1, noisy));
  std::size_t checked = 0;
  for (double gx = 2.3; gx < 7.8; gx += 0.55) {
    for (double gy = 1.3; gy < 4.8; gy += 0.45) {
      for (double yaw = -3.0; yaw < 3.2; yaw += 0.9) {
        const Pose2D robot = robotAt(walls.origin(), gx, gy, yaw);
        const ad::WallsResult w = walls.wallsAround(robot);
        ASSERT_TRUE(w.outcome == WallsOutcome::Closed || w.outcome == WallsOutcome::OpenToWindow)
            << ad::toString(w.outcome);
        expectValidRoom(w.room);
        ASSERT_LE(w.room.size(), 256U);
        for (const Point2& p : w.room) {  // the robot-aligned 10 m window, plus the offset
          ASSERT_LE(std::abs(p.x()), 5.0 + 2 * kRes);
          ASSERT_LE(std::abs(p.y()), 5.0 + 2 * kRes);
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 500U);
}

TEST(MapWalls, BadGridsAndOptionsAreRefused) {
  ad::OccupancyGrid g = makeGrid(20, 10, {}, 0, keep);
  g.data.pop_back();
  try {
    ad::MapWalls bad(g);
    FAIL() << "a short data array must be refused";
  } catch (const ad::InvalidMapError& e) {
    EXPECT_EQ(std::string(e.what()),
              "MapWalls: map.data.size() = 199 must equal width * height = 200");
  }
  g = makeGrid(20, 10, {}, 0, keep);
  g.resolution = 0.0;
  EXPECT_THROW(ad::MapWalls{g}, ad::InvalidMapError);
  g = makeGrid(20, 10, {}, 0, keep);
  g.origin.yaw = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ad::MapWalls{g}, ad::InvalidMapError);
  g = makeGrid(20, 10, {}, 0, keep);
  g.width = 0;
  g.data.clear();
  EXPECT_THROW(ad::MapWalls{g}, ad::InvalidMapError);

  g = makeGrid(20, 10, {}, 0, keep);
  ad::MapWallsOptions o;
  o.window_m = 0.0;
  EXPECT_THROW((ad::MapWalls{g, o}), sngnn2d::ConfigError);
  o = {};
  o.max_points = 300;
  EXPECT_THROW((ad::MapWalls{g, o}), sngnn2d::ConfigError);
  o = {};
  o.occupied_threshold = 0;
  EXPECT_THROW((ad::MapWalls{g, o}), sngnn2d::ConfigError);
  // A window far too fine for its size.
  g.resolution = 0.001;
  o = {};
  o.window_m = 50.0;
  EXPECT_THROW((ad::MapWalls{g, o}), sngnn2d::ConfigError);

  const ad::MapWalls fine(makeGrid(20, 10, {}, 0, keep));
  EXPECT_THROW(fine.wallsAround({std::numeric_limits<double>::infinity(), 0.0, 0.0}),
               sngnn2d::ConfigError);
  EXPECT_EQ(fine.frameId(), "map");
}
