// The planner-side grid types of the adapters, named once (docs/conventions.md, "Planner grids").
//
// The engine's map (sngnn2d::MapF, 73 x 73) is in image order: row 0 ahead, column 0 left.
// Planner grids are in the order of nav_msgs/OccupancyGrid and Nav2 (REP 103 grid convention):
//
//   cell (i, j): i = column index, along +x;  j = row index, along +y
//   centre:      x = origin_x + (i + 0.5) * resolution,   y = origin_y + (j + 0.5) * resolution
//   storage:     row-major from the origin cell, value (i, j) at element j * width + i,
//                i.e. grid(j, i) for a GridF
//
// (origin_x, origin_y) is the outer corner of cell (0, 0), the corner with the smallest x and y,
// as the origin of an OccupancyGrid's MapMetaData and of a map_server YAML file. Planner grids are
// axis-aligned in their frame (origin yaw 0).
//
// Values of a cost grid are cost in [0, 1] (cost = 1 - acceptability); NaN marks an unknown cell.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string_view>

#include "sngnn2d/adapters/errors.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d::adapters {

/// A float grid, row-major. In planner grids: grid(j, i) with j along +y and i along +x.
using GridF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A byte grid, row-major, same order as GridF.
using GridU8 = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// What the values of a map mean.
enum class ValueKind : std::uint8_t {
  Acceptability,  ///< the engine's output: 1 = fine for the robot to stand there
  Cost,           ///< 1 - acceptability: 0 = free, 1 = the worst social cost
};

/// A pose in the plane: position [m] and heading [rad, counter-clockwise from +x]. The one planar
/// pose type of the project (sngnn2d/base/geometry.hpp), named here for the adapters' users.
using ::sngnn2d::Pose2D;

/// Interpolation when a map is resampled into another grid.
enum class Interpolation : std::uint8_t {
  Nearest,   ///< value of the source cell containing the point (each source cell is a square)
  Bilinear,  ///< bilinear between the four nearest source cell centres
};

/// Largest planner grid side accepted by the adapters [cells] (a 1 km map at 5 cm).
inline constexpr int kMaxGridSide = 20000;
/// Largest planner grid accepted by the adapters [cells] (400 MB as float).
inline constexpr long long kMaxGridCells = 100'000'000LL;

/// Geometry of an axis-aligned planner grid (MapMetaData without the yaw).
struct GridGeometry {
  double resolution = 0.05;  ///< side of a cell [m/cell]; finite and > 0
  int width = 0;             ///< cells along +x; 1 .. kMaxGridSide
  int height = 0;            ///< cells along +y; 1 .. kMaxGridSide
  double origin_x = 0.0;     ///< x of the outer corner of cell (0, 0) [m]; finite
  double origin_y = 0.0;     ///< y of the outer corner of cell (0, 0) [m]; finite

  /// Checks the fields (limits above, width * height <= kMaxGridCells).
  /// @param where  name of the calling function, put at the front of the message.
  /// @throws ConfigError naming the function, the field and the value, e.g.
  ///         "placeInWorld: geometry.resolution = 0 must be finite and > 0".
  void validate(std::string_view where = "GridGeometry::validate") const;

  /// Centre of cell (i, j) [m]. No bounds check.
  double cellCentreX(int i) const { return origin_x + (i + 0.5) * resolution; }
  double cellCentreY(int j) const { return origin_y + (j + 0.5) * resolution; }

  /// The cell containing point (x, y) [m] as {i, j}, or std::nullopt outside the grid or for a
  /// non-finite point. A point on a shared edge belongs to the cell with the larger index.
  std::optional<Eigen::Vector2i> cellAt(double x, double y) const;

  /// Number of cells.
  long long cells() const { return static_cast<long long>(width) * height; }

  friend bool operator==(const GridGeometry&, const GridGeometry&) = default;
};

/// A cost grid: cost in [0, 1] per cell, NaN = unknown, cost(j, i) in the order above.
struct CostGrid {
  GridGeometry geometry;
  GridF cost;  ///< geometry.height rows x geometry.width columns
};

/// Geometry of the engine's map seen as a planner grid in the robot frame: 73 x 73 cells of
/// kCellSpacingM, origin (-4 - s/2, -4 - s/2) so that cell centres coincide with the map's.
GridGeometry robotFrameGeometry();

/// Cost from the engine's acceptability: 1 - acceptability, cell by cell, same (image) order.
/// @param acceptability  kMapSize x kMapSize, values in [0, 1].
/// @throws InvalidMapError when the map is not 73 x 73, or a value is
///         NaN, infinite or outside [0, 1]; the message names the cell and the value.
MapF costFromAcceptability(const MapF& acceptability);

/// Acceptability from cost: the inverse of costFromAcceptability, with the same checks.
MapF acceptabilityFromCost(const MapF& cost);

/// Reorders the engine's robot-centred map into a planner grid in the robot frame (frame_id = the
/// robot base frame). With s = kCellSpacingM and N = kMapSize - 1 = 72:
///
///   grid cell (i, j)  <-  map cell (row r = N - i, column c = N - j)
///
/// because map row r is at x = 4 - r s (row 0 ahead) and grid column i is at
/// x = -4 - s/2 + (i + 0.5) s = -4 + i s; likewise column c is at y = 4 - c s, grid row j at
/// y = -4 + j s. The geometry is robotFrameGeometry(). Values are copied unchanged.
/// @param map  kMapSize x kMapSize, any values (cost or acceptability), no NaN.
/// @throws InvalidMapError when the map is not 73 x 73 or holds a non-finite value.
CostGrid robotFrameGrid(const MapF& map);

/// Inverse of robotFrameGrid: the engine's image order from a robot-frame planner grid.
/// @throws InvalidMapError when grid.geometry is not robotFrameGeometry() (up to 1e-9 m) or the
///         grid size does not match.
MapF imageOrderFromRobotFrameGrid(const CostGrid& grid);

/// Checks that a map is kMapSize x kMapSize.
/// @throws InvalidMapError "<where>: <field> is <rows> x <cols>, expected 73 x 73".
void requireMapSize(const MapF& map, std::string_view where, std::string_view field);

/// Checks that a cost grid's geometry is valid and its matrix is geometry.height x geometry.width.
/// @throws ConfigError for an invalid geometry, InvalidMapError for a size mismatch.
void requireGridMatches(const CostGrid& grid, std::string_view where, std::string_view field);

/// Checks that every value is finite and, when `unit_range`, inside [0, 1].
/// @throws InvalidMapError naming the first bad cell (row, column) and its value.
void requireFinite(const GridF& values, std::string_view where, std::string_view field,
                   bool unit_range);

}  // namespace sngnn2d::adapters
