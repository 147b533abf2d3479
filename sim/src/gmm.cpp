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

std::vector<Gauss> gaussians(const Scene& scene, const GmmParams& p) {
  std::vector<Gauss> gs;
  gs.reserve(scene.humans.size() + scene.interactions.size());
  for (const Human& h : scene.humans) {
    gs.push_back({h.x, h.y, std::cos(h.yaw), std::sin(h.yaw), inv2s2(p.sigma_front_m),
                  inv2s2(p.sigma_rear_m), inv2s2(p.sigma_side_m)});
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

}  // namespace

double gmmCostAt(const Scene& scene, const GmmParams& params, double x, double y) {
  params.validate();
  double best = 0.0;
  for (const Gauss& g : gaussians(scene, params)) best = std::max(best, g.at(x, y));
  return best;
}

void gmmCostMap(const Scene& scene, const GmmParams& params, MapF& out) {
  params.validate();
  if (out.rows() != kMapSize || out.cols() != kMapSize) out.resize(kMapSize, kMapSize);
  out.setZero();
  const std::vector<Gauss> gs = gaussians(scene, params);
  for (int r = 0; r < kMapSize; ++r) {
    const double x = kMapHalfWidthM - r * kCellSpacingM;
    for (int c = 0; c < kMapSize; ++c) {
      const double y = kMapHalfWidthM - c * kCellSpacingM;
      double best = 0.0;
      for (const Gauss& g : gs) best = std::max(best, g.at(x, y));
      out(r, c) = static_cast<float>(best);
    }
  }
}

MapF gmmCostMap(const Scene& scene, const GmmParams& params) {
  MapF out(kMapSize, kMapSize);
  gmmCostMap(scene, params, out);
  return out;
}

}  // namespace sngnn2d::sim
