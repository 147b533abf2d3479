#include "sngnn2d/sim/gmm.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sngnn2d/base/check.hpp"

namespace sngnn2d::sim {

void GmmParams::validate() const {
  constexpr const char* kWhere = "GmmParams::validate";
  check::positive(sigma_front_m, kWhere, "sigma_front_m");
  check::positive(sigma_rear_m, kWhere, "sigma_rear_m");
  check::positive(sigma_side_m, kWhere, "sigma_side_m");
  check::positive(interaction_along_factor, kWhere, "interaction_along_factor");
  check::positive(interaction_along_min_m, kWhere, "interaction_along_min_m");
  check::positive(interaction_sigma_across_m, kWhere, "interaction_sigma_across_m");
}

namespace {

/// One oriented Gaussian: centre, unit axis, and 1 / (2 s^2) along (front / rear) and across.
struct Gauss {
  double cx, cy, ux, uy;
  double k_front, k_rear, k_across;
  double at(double x, double y) const {
    const double dx = x - cx;
    const double dy = y - cy;
    const double a = dx * ux + dy * uy;
    const double l = -dx * uy + dy * ux;
    return std::exp(-(a * a * (a >= 0.0 ? k_front : k_rear) + l * l * k_across));
  }
};

double inv2s2(double s) {
  return 1.0 / (2.0 * s * s);
}

/// The Gaussians of gmm (`vel` null) or gmm-vel (gmm.hpp).
std::vector<Gauss> gaussians(const Scene& scene, const GmmParams& p, const GmmVelParams* vel) {
  std::vector<Gauss> gs;
  gs.reserve(scene.humans.size() + scene.interactions.size());
  for (const Human& h : scene.humans) {
    Gauss g{h.x,
            h.y,
            std::cos(h.yaw),
            std::sin(h.yaw),
            inv2s2(p.sigma_front_m),
            inv2s2(p.sigma_rear_m),
            inv2s2(p.sigma_side_m)};
    const double speed = std::hypot(h.vx, h.vy);
    if (vel != nullptr && speed >= vel->still_speed_mps && speed > 0.0) {
      g.ux = h.vx / speed;  // turned to the velocity
      g.uy = h.vy / speed;
      g.k_front /= 1.0 + vel->speed_factor * speed;  // 1 / (2 s^2) with the variance stretched
    }
    gs.push_back(g);
  }
  auto position = [&](EntityId id, double& x, double& y) {
    for (const Human& h : scene.humans) {
      if (h.id == id) {
        x = h.x;
        y = h.y;
        return true;
      }
    }
    for (const Object& o : scene.objects) {
      if (o.id == id) {
        x = o.x;
        y = o.y;
        return true;
      }
    }
    return false;
  };
  for (const Interaction& i : scene.interactions) {
    double x1, y1, x2, y2;
    if (!position(i.a, x1, y1) || !position(i.b, x2, y2)) continue;
    const double len = std::hypot(x2 - x1, y2 - y1);
    const double ux = len > 1e-9 ? (x2 - x1) / len : 1.0;
    const double uy = len > 1e-9 ? (y2 - y1) / len : 0.0;
    const double s_along = std::max(p.interaction_along_factor * len, p.interaction_along_min_m);
    const double k = inv2s2(s_along);
    gs.push_back(
        {0.5 * (x1 + x2), 0.5 * (y1 + y2), ux, uy, k, k, inv2s2(p.interaction_sigma_across_m)});
  }
  return gs;
}

double costAt(const std::vector<Gauss>& gs, double amplitude, double x, double y) {
  double best = 0.0;
  for (const Gauss& g : gs) best = std::max(best, g.at(x, y));
  return amplitude * best;
}

void fillMap(const std::vector<Gauss>& gs, double amplitude, MapF& out) {
  if (out.rows() != kMapSize || out.cols() != kMapSize) out.resize(kMapSize, kMapSize);
  for (int r = 0; r < kMapSize; ++r) {
    const double x = kMapHalfWidthM - r * kCellSpacingM;
    for (int c = 0; c < kMapSize; ++c) {
      const double y = kMapHalfWidthM - c * kCellSpacingM;
      out(r, c) = static_cast<float>(costAt(gs, amplitude, x, y));
    }
  }
}

}  // namespace

void GmmVelParams::validate() const {
  constexpr const char* kWhere = "GmmVelParams::validate";
  gmm.validate();
  check::nonNegative(speed_factor, kWhere, "speed_factor");
  check::nonNegative(still_speed_mps, kWhere, "still_speed_mps");
  check::that(std::isfinite(amplitude) && amplitude > 0.0 && amplitude <= 1.0, kWhere, "amplitude",
              amplitude, "must be in (0, 1] (a social cost is a weight, never lethal)");
}

double gmmCostAt(const Scene& scene, const GmmParams& params, double x, double y) {
  params.validate();
  return costAt(gaussians(scene, params, nullptr), 1.0, x, y);
}

void gmmCostMap(const Scene& scene, const GmmParams& params, MapF& out) {
  params.validate();
  fillMap(gaussians(scene, params, nullptr), 1.0, out);
}

double gmmVelCostAt(const Scene& scene, const GmmVelParams& params, double x, double y) {
  params.validate();
  return costAt(gaussians(scene, params.gmm, &params), params.amplitude, x, y);
}

void gmmVelCostMap(const Scene& scene, const GmmVelParams& params, MapF& out) {
  params.validate();
  fillMap(gaussians(scene, params.gmm, &params), params.amplitude, out);
}

MapF gmmVelCostMap(const Scene& scene, const GmmVelParams& params) {
  MapF out(kMapSize, kMapSize);
  gmmVelCostMap(scene, params, out);
  return out;
}

MapF gmmCostMap(const Scene& scene, const GmmParams& params) {
  MapF out(kMapSize, kMapSize);
  gmmCostMap(scene, params, out);
  return out;
}

}  // namespace sngnn2d::sim
