// Domain types and the map geometry, named once. docs/conventions.md draws them.
//
// Frames: the robot frame of ROS REP 103. x forward, y left, yaw counter-clockwise from +x.
// Units: metres and radians everywhere in the engine.
//
// The output map is kMapSize x kMapSize cells whose centres are spaced kCellSpacingM apart and
// span [-kMapHalfWidthM, +kMapHalfWidthM] in x and y. Cell (row r, column c) is centred at
//   x = kMapHalfWidthM - r * kCellSpacingM,   y = kMapHalfWidthM - c * kCellSpacingM,
// so row 0 is 4 m ahead, column 0 is 4 m to the left, and an image of the map shows the scene
// from above with the robot facing up. Cell (kCentreCell, kCentreCell) is the robot itself.
// Storage is row-major: value (r, c) is element r * kMapSize + c.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>

#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d {

/// Cells along each side of the output map.
inline constexpr int kMapSize = 73;
/// Number of cells in the map.
inline constexpr int kMapCells = kMapSize * kMapSize;
/// Distance between the first and last cell centre along a side [m].
inline constexpr double kMapWidthM = 8.0;
inline constexpr double kMapHalfWidthM = kMapWidthM / 2.0;
/// Distance between neighbouring cell centres [m/cell] (8/72 m, about 0.111 m).
inline constexpr double kCellSpacingM = kMapWidthM / (kMapSize - 1);
/// Row and column of the robot's own cell.
inline constexpr int kCentreCell = kMapSize / 2;

// Point2 (a 2D point or vector [m]) and Pose2D come from sngnn2d/base/geometry.hpp.

/// A map of floats, row-major, kMapSize x kMapSize in the engine's cell order (see above).
/// Values from the model are acceptability in [0, 1] (1 = fine for the robot to stand there).
using MapF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A cell of the output map.
struct CellIndex {
  int row = 0;  ///< 0 = 4 m ahead of the robot, kMapSize - 1 = 4 m behind.
  int col = 0;  ///< 0 = 4 m to the robot's left, kMapSize - 1 = 4 m to its right.
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

/// Centre of a map cell in the robot frame [m].
inline Point2 cellCentre(CellIndex cell) {
  return {kMapHalfWidthM - cell.row * kCellSpacingM, kMapHalfWidthM - cell.col * kCellSpacingM};
}

/// The cell whose centre is nearest to robot-frame point (x, y) [m], or std::nullopt when the point
/// lies outside the map (more than half a cell beyond the outer cell centres) or is not finite.
inline std::optional<CellIndex> cellAt(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  const double r = std::round((kMapHalfWidthM - x) / kCellSpacingM);
  const double c = std::round((kMapHalfWidthM - y) / kCellSpacingM);
  if (r < 0 || r >= kMapSize || c < 0 || c >= kMapSize) return std::nullopt;
  return CellIndex{static_cast<int>(r), static_cast<int>(c)};
}

/// Node types of the scene graph, in the order of the one-hot block of the node features.
enum class NodeType : std::uint8_t { Human = 0, Object = 1, Room = 2, Wall = 3, Grid = 4 };
inline constexpr int kNumNodeTypes = 5;

}  // namespace sngnn2d
