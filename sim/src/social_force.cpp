#include "sngnn2d/sim/social_force.hpp"

#include <algorithm>
#include <cmath>

#include "sngnn2d/base/check.hpp"

namespace sngnn2d::sim {

void SocialForceParams::validate() const {
  constexpr const char* kWhere = "SocialForceParams::validate";
  check::positive(tau_s, kWhere, "tau_s");
  check::nonNegative(v0_m2ps2, kWhere, "v0_m2ps2");
  check::positive(sigma_m, kWhere, "sigma_m");
  check::nonNegative(u0_m2ps2, kWhere, "u0_m2ps2");
  check::positive(r_m, kWhere, "r_m");
  check::nonNegative(step_time_s, kWhere, "step_time_s");
  check::that(std::isfinite(fov_half_angle_rad) && fov_half_angle_rad >= 0.0 &&
                  fov_half_angle_rad <= 3.1416,
              kWhere, "fov_half_angle_rad", fov_half_angle_rad, "must be in [0, pi]");
  check::inRange(out_of_view_factor, 0.0, 1.0, kWhere, "out_of_view_factor");
  check::that(std::isfinite(max_speed_factor) && max_speed_factor >= 1.0, kWhere,
              "max_speed_factor", max_speed_factor, "must be finite and >= 1");
  check::positive(body_radius_m, kWhere, "body_radius_m");
  check::positive(interaction_range_m, kWhere, "interaction_range_m");
}

namespace {

/// -grad_{r_ab} V_ab(b(r_ab)) for the elliptic potential, b's step s_b = v_b * step_time.
Point2 personRepulsion(const Point2& r_ab, const Point2& s_b, const SocialForceParams& p) {
  const double n1 = r_ab.norm();
  const Point2 r2 = r_ab - s_b;
  const double n2 = r2.norm();
  if (n1 < 1e-9) return Point2::Zero();
  const double sum = n1 + n2;
  const double in_sqrt = sum * sum - s_b.squaredNorm();
  if (in_sqrt <= 1e-12) return Point2::Zero();
  const double b = 0.5 * std::sqrt(in_sqrt);
  // db/dr = (n1 + n2) / (4 b) * (r/n1 + (r - s)/n2)
  Point2 grad_b = r_ab / n1;
  if (n2 > 1e-9) grad_b += r2 / n2;
  grad_b *= sum / (4.0 * b);
  // -dV/db = V0/sigma exp(-b/sigma) > 0 pushes along +grad_b (b grows away from the other).
  return (p.v0_m2ps2 / p.sigma_m) * std::exp(-b / p.sigma_m) * grad_b;
}

}  // namespace

Point2 socialForce(const Walker& walker, const std::vector<Agent>& others,
                   const std::vector<Segment>& obstacles, const SocialForceParams& params) {
  Point2 to_target = walker.target - walker.position;
  const double dist = to_target.norm();
  const Point2 e = dist > 1e-9 ? Point2(to_target / dist) : Point2::Zero();
  Point2 force = (walker.desired_speed * e - walker.velocity) / params.tau_s;
  const double cos_fov = std::cos(params.fov_half_angle_rad);
  for (const Agent& other : others) {
    const Point2 r_ab = walker.position - other.position;
    const double d = r_ab.norm();
    if (d > params.interaction_range_m || d < 1e-9) continue;
    Point2 f = personRepulsion(r_ab, other.velocity * params.step_time_s, params);
    if (other.body_radius_m > 0.0) {
      const double gap = std::max(d - other.body_radius_m, 0.0);
      f += (params.u0_m2ps2 / params.r_m) * std::exp(-gap / params.r_m) * (r_ab / d);
    }
    // In view when the other is within the cone around the desired direction.
    const bool in_view = e.squaredNorm() == 0.0 || e.dot(-r_ab) >= d * cos_fov;
    if (!in_view) f *= params.out_of_view_factor;
    force += f;
  }
  for (const Segment& s : obstacles) {
    const Point2 r = walker.position - closestPointOnSegment(walker.position, s);
    const double d = r.norm();
    if (d < 1e-9 || d > 10.0 * params.r_m) continue;
    force += (params.u0_m2ps2 / params.r_m) * std::exp(-d / params.r_m) * (r / d);
  }
  return force;
}

void integrateWalker(Walker& walker, const Point2& force, const std::vector<Segment>& walls,
                     const std::vector<Point2>& room, const SocialForceParams& params, double dt) {
  const Point2 old_position = walker.position;
  walker.velocity += force * dt;
  const double vmax = params.max_speed_factor * walker.desired_speed;
  const double speed = walker.velocity.norm();
  if (speed > vmax) walker.velocity *= vmax / speed;
  walker.position += walker.velocity * dt;
  // Hard constraint: keep body_radius from every wall (a few passes settle inner corners).
  for (int pass = 0; pass < 3; ++pass) {
    bool moved = false;
    for (const Segment& s : walls) {
      const Point2 c = closestPointOnSegment(walker.position, s);
      Point2 n = walker.position - c;
      const double d = n.norm();
      if (d >= params.body_radius_m) continue;
      if (d > 1e-9) {
        n /= d;
      } else {  // on the wall: push towards where it came from
        n = old_position - c;
        if (n.norm() < 1e-9) continue;
        n.normalize();
      }
      walker.position = c + params.body_radius_m * n;
      const double into = walker.velocity.dot(n);
      if (into < 0.0) walker.velocity -= into * n;
      moved = true;
    }
    if (!moved) break;
  }
  if (!room.empty() && !pointInPolygon(walker.position, room)) {
    walker.position = old_position;
    walker.velocity.setZero();
  }
}

}  // namespace sngnn2d::sim
