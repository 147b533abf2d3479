#include "sngnn2d/sim/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sngnn2d::sim {

Point2 closestPointOnSegment(const Point2& p, const Segment& s) {
  const Point2 d = s.b - s.a;
  const double len2 = d.squaredNorm();
  if (len2 <= 0.0) return s.a;
  const double t = std::clamp((p - s.a).dot(d) / len2, 0.0, 1.0);
  return s.a + t * d;
}

double distanceToSegment(const Point2& p, const Segment& s) {
  return (p - closestPointOnSegment(p, s)).norm();
}

namespace {
double cross(const Point2& a, const Point2& b) {
  return a.x() * b.y() - a.y() * b.x();
}
bool onSegment(const Point2& p, const Point2& q, const Point2& r) {  // q on p-r, given collinear
  return q.x() <= std::max(p.x(), r.x()) && q.x() >= std::min(p.x(), r.x()) &&
         q.y() <= std::max(p.y(), r.y()) && q.y() >= std::min(p.y(), r.y());
}
}  // namespace

bool segmentsIntersect(const Point2& p1, const Point2& p2, const Point2& q1, const Point2& q2) {
  const double d1 = cross(q2 - q1, p1 - q1);
  const double d2 = cross(q2 - q1, p2 - q1);
  const double d3 = cross(p2 - p1, q1 - p1);
  const double d4 = cross(p2 - p1, q2 - p1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  if (d1 == 0 && onSegment(q1, p1, q2)) return true;
  if (d2 == 0 && onSegment(q1, p2, q2)) return true;
  if (d3 == 0 && onSegment(p1, q1, p2)) return true;
  if (d4 == 0 && onSegment(p1, q2, p2)) return true;
  return false;
}

std::vector<Segment> polygonEdges(const std::vector<Point2>& polygon) {
  std::vector<Segment> edges;
  const std::size_t n = polygon.size();
  if (n < 2) return edges;
  edges.reserve(n);
  for (std::size_t k = 0; k < n; ++k) edges.push_back({polygon[k], polygon[(k + 1) % n]});
  return edges;
}

bool pointInPolygon(const Point2& p, const std::vector<Point2>& polygon) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x();
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double distanceToSegments(const Point2& p, const std::vector<Segment>& segments) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : segments) best = std::min(best, distanceToSegment(p, s));
  return best;
}

double distanceToPolygonArea(const Point2& p, const std::vector<Point2>& polygon) {
  if (pointInPolygon(p, polygon)) return 0.0;
  return distanceToSegments(p, polygonEdges(polygon));
}

std::vector<Point2> rectangleCorners(const Point2& centre, double yaw, double length,
                                     double width) {
  const Point2 u = headingVector(yaw) * (length / 2.0);
  const Point2 v = Point2(-std::sin(yaw), std::cos(yaw)) * (width / 2.0);
  return {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
}

}  // namespace sngnn2d::sim
