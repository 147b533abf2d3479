// Small 2D geometry helpers of the simulator: segments, polygons, rotated rectangles. The point
// type, angle wrapping and the polygon area are the shared ones of sngnn2d/base/geometry.hpp
// (Point2, wrapAngle, signedArea). Units: metres and radians. Frames: whatever frame the caller's
// points are in (the simulator works in its world frame, x and y in metres, yaw
// counter-clockwise from +x).
#pragma once

#include <cmath>
#include <vector>

#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d::sim {

/// A line segment from a to b [m].
struct Segment {
  Point2 a = Point2::Zero();
  Point2 b = Point2::Zero();
};

/// Unit vector of heading `yaw` [rad].
inline Point2 headingVector(double yaw) {
  return {std::cos(yaw), std::sin(yaw)};
}

/// The point of segment s closest to p.
Point2 closestPointOnSegment(const Point2& p, const Segment& s);

/// Distance from p to segment s [m].
double distanceToSegment(const Point2& p, const Segment& s);

/// Whether the open segments p1-p2 and q1-q2 cross (touching at an end point counts).
bool segmentsIntersect(const Point2& p1, const Point2& p2, const Point2& q1, const Point2& q2);

/// The closed polygon's edges (the last vertex connects back to the first).
std::vector<Segment> polygonEdges(const std::vector<Point2>& polygon);

/// Even-odd point-in-polygon test (either winding). Points on the boundary may go either way.
bool pointInPolygon(const Point2& p, const std::vector<Point2>& polygon);

/// Distance from p to the nearest of `segments` [m]; +infinity when there are none.
double distanceToSegments(const Point2& p, const std::vector<Segment>& segments);

/// Distance from p to a closed polygon's area: 0 inside, the distance to the boundary outside.
double distanceToPolygonArea(const Point2& p, const std::vector<Point2>& polygon);

/// Corners of a rectangle centred at `centre`, `length` along heading `yaw` and `width` across,
/// counter-clockwise.
std::vector<Point2> rectangleCorners(const Point2& centre, double yaw, double length, double width);

}  // namespace sngnn2d::sim
