// Walls from the static map: the room polygon the engine takes (Scene::room, robot frame), cut
// from a nav_msgs/OccupancyGrid around the robot (docs/adapters.md, "Inputs from a ROS 2 robot").
//
//   sngnn2d::adapters::MapWalls walls(occupancy_grid);          // once per map: thresholded here
//   auto w = walls.wallsAround(robot_in_map);                   // per scene
//   scene.room = w.room;                                        // empty: no walls known
//
// The grid is in ROS convention: cell (i, j), i along the origin's x, j along its y (row 0 is the
// BOTTOM row, the smallest y), data[j * width + i], origin = pose of the outer corner of cell
// (0, 0), values 0..100 and -1 unknown. A cell is
//   occupied  value >= occupied_threshold (65: map_server's occupied_thresh 0.65), and values
//             above 100 (not ROS; treated like 100);
//   unknown   value < 0;
//   free      otherwise.
// Unknown is NOT wall: it is passable for the region below, so only occupied cells make walls.
//
// Per scene, in the robot-aligned square window of side window_m centred on the robot:
//  1. the passable cells (free or unknown) inside the window, in the map's own cells (no
//     resampling); cells beyond the grid are unknown; the window's edge bounds everything;
//  2. the 4-connected region of passable cells containing the robot (cv::floodFill); when the
//     robot's cell is occupied, the nearest passable cell within seed_search_radius_m seeds it;
//  3. its outer contour (cv::findContours; holes, i.e. furniture and clutter inside, are left
//     out), simplified with cv::approxPolyDP to simplify_tolerance_cells (raised by factors of
//     1.5 until at most max_points vertices remain);
//  4. each vertex moved half a cell outwards (a mitred offset), so that the polygon runs along the
//     faces of the cells bounding the region, not through the centres of its outermost cells;
//  5. into the robot frame: p_robot = R(-yaw) (p_map - t) with the robot pose (t, yaw) in the
//     map's frame, the map's origin yaw honoured.
// Where the region reaches the window's edge (an open corridor, a door, unknown space) the polygon
// follows the window's edge there. See docs/adapters.md for what the model then sees.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sngnn2d/adapters/costmap.hpp"  // OccupancyGrid
#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d::adapters {

/// How walls are cut from the map. Validate with validate() (the MapWalls constructor does).
struct MapWallsOptions {
  /// Cells with a value >= this are walls [0..100 occupancy]; 1 .. 100. map_server's
  /// occupied_thresh (0.65) loads as values above 65 in trinary mode, 65 .. 100 in scale mode.
  int occupied_threshold = 65;
  /// Side of the square window around the robot, aligned with the robot [m]; 1 .. 50. The engine
  /// paints 8 m x 8 m: 10 m leaves a 1 m margin, so the window's own edge (drawn as wall where the
  /// region is open) lies outside the painted square and crosses no grid cell, while real walls
  /// up to 1 m beyond the painted square still shape the room.
  double window_m = 10.0;
  /// approxPolyDP tolerance [cells]; 0.1 .. 20. 1.5 cells removes the staircase of walls that
  /// are not aligned with the grid and keeps corners within a cell.
  double simplify_tolerance_cells = 1.5;
  /// Most vertices of the polygon; 3 .. 256 (SceneLimits::max_room_points).
  std::size_t max_points = 256;
  /// When the robot's own cell is occupied (a robot touching a wall, a localisation error), the
  /// nearest passable cell within this distance seeds the region [m]; 0 .. 2.
  double seed_search_radius_m = 0.5;

  /// @throws ConfigError naming the field and the value, e.g.
  ///         "MapWallsOptions::validate: window_m = 0 must be in [1, 50]".
  void validate() const;
};

/// How the room polygon came out.
enum class WallsOutcome : std::uint8_t {
  Closed,            ///< the region is enclosed by occupied cells within the window
  OpenToWindow,      ///< the region reaches the window's edge: the polygon follows it there
  RobotInObstacle,   ///< no passable cell within seed_search_radius_m of the robot: no room
  NoKnownFreeSpace,  ///< the region holds no free cell (only unknown: off the map): no room
  TooSmall,          ///< the region simplifies to fewer than 3 points or a negligible area: no room
};

/// Name of an outcome ("closed", "open to the window", ...).
std::string_view toString(WallsOutcome outcome);

/// The walls around the robot.
struct WallsResult {
  /// The room polygon in the robot frame [m], counter-clockwise, implicitly closed, at most
  /// max_points vertices: Scene::room. Empty (no walls known) for the last three outcomes.
  std::vector<Point2> room;
  WallsOutcome outcome = WallsOutcome::Closed;
  /// The approxPolyDP tolerance finally used [cells] (above the option when max_points forced it).
  double tolerance_cells = 0.0;
  /// Cells of the region (its area is region_cells * resolution^2).
  std::size_t region_cells = 0;
};

/// A static map, thresholded once, and the walls around any robot pose in it.
/// wallsAround is const and keeps no state: several threads may call it at once.
class MapWalls {
 public:
  /// Thresholds the grid (the grid is static: this is the per-map cache).
  /// @throws InvalidMapError when the grid is unusable: resolution not finite or <= 0, width or
  ///         height 0 or above kMaxGridSide, more than kMaxGridCells cells, data.size() !=
  ///         width * height, origin not finite; the message names the field and the value.
  /// @throws ConfigError when the options are invalid.
  explicit MapWalls(const OccupancyGrid& map, const MapWallsOptions& options = {});

  /// The room polygon around the robot.
  /// @param robot_in_map  the robot's pose in the map's frame (frameId()) [m, m, rad], e.g.
  ///                      planarPose(tf.lookup(walls.frameId(), "base_link", stamp)).
  /// @throws ConfigError when the pose is not finite.
  WallsResult wallsAround(const Pose2D& robot_in_map) const;

  const std::string& frameId() const { return frame_id_; }
  const MapWallsOptions& options() const { return options_; }
  double resolution() const { return resolution_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  const Pose2D& origin() const { return origin_; }

  /// The cell class used: 0 free, 1 unknown, 2 occupied, for cell (i, j); unknown beyond the grid.
  std::uint8_t cellClass(long long i, long long j) const;

  static constexpr std::uint8_t kFree = 0;
  static constexpr std::uint8_t kUnknown = 1;
  static constexpr std::uint8_t kOccupied = 2;

 private:
  MapWallsOptions options_;
  std::string frame_id_;
  double resolution_ = 0.0;
  std::uint32_t width_ = 0;
  std::uint32_t height_ = 0;
  Pose2D origin_;
  std::vector<std::uint8_t> classes_;  ///< width * height, data order (j * width + i)
};

}  // namespace sngnn2d::adapters
