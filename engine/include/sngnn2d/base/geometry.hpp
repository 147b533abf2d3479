// 2D basics named once: the point type, the planar pose, angle wrapping, polygon area.
// Units: metres and radians; yaw counter-clockwise from +x (REP 103). docs/conventions.md.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

namespace sngnn2d {

/// A 2D point or vector [m]. Fixed size: a small invariant.
using Point2 = Eigen::Vector2d;

/// A pose in the plane: position [m] and heading [rad, counter-clockwise from +x].
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  friend bool operator==(const Pose2D&, const Pose2D&) = default;
};

/// Angle wrapped into (-pi, pi] [rad]. Not finite in, not finite out.
inline double wrapAngle(double angle) {
  constexpr double kPi = std::numbers::pi;
  angle = std::remainder(angle, 2.0 * kPi);  // [-pi, pi]
  if (angle <= -kPi) angle += 2.0 * kPi;
  return angle;
}

/// Signed area of a polygon [m^2] (shoelace), positive when its vertices run counter-clockwise.
/// The last vertex connects back to the first; fewer than 3 vertices give 0.
inline double signedArea(const std::vector<Point2>& polygon) {
  if (polygon.size() < 3) return 0.0;
  // Shoelace as a fan of triangles around the first vertex: the same sum, with coordinates
  // relative to the polygon (less cancellation far from the origin).
  const Point2& origin = polygon.front();
  double twice_area = 0.0;
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
    const Point2 a = polygon[i] - origin;
    const Point2 b = polygon[i + 1] - origin;
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice_area;
}

}  // namespace sngnn2d
