// Constant-velocity prediction and the combination rule (motion.hpp). docs/dynamics.md explains
// the choices.
#include "sngnn2d/motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>
#include <utility>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/geometry.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d {
namespace {

constexpr std::size_t kMaxTimes = 64;
/// Iterations of the ternary and bisection searches of the wall rule: they narrow the horizon
/// by (2/3)^80 (about 1e-14) and 2^-80.
constexpr int kSearchIterations = 80;

/// Union-find over human indices.
class Groups {
 public:
  explicit Groups(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the root is the lowest index
  }

 private:
  std::vector<std::size_t> parent_;
};

/// Distance from point p to segment [a, b] [m].
double segmentDistance(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 e = b - a;
  const double len2 = e.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + u * e)).norm();
}

/// The latest time in [0, horizon] up to which a point starting at p and moving with v keeps a
/// distance of at least min(margin, its starting distance) from wall segment [a, b]; horizon when
/// it never comes closer. The distance along a straight path is convex in time: a ternary search
/// finds its minimum, a bisection the first time it reaches the threshold.
double timeToWall(const Point2& p, const Point2& v, const Point2& a, const Point2& b, double margin,
                  double horizon) {
  const auto dist = [&](double s) { return segmentDistance(p + s * v, a, b); };
  const double limit = std::min(margin, dist(0.0));
  double lo = 0.0, hi = horizon;
  for (int k = 0; k < kSearchIterations; ++k) {  // argmin of the convex distance on [0, horizon]
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (dist(m1) <= dist(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double s_min = 0.5 * (lo + hi);
  if (!(dist(s_min) < limit)) return horizon;
  lo = 0.0;  // dist(lo) >= limit
  hi = s_min;
  for (int k = 0; k < kSearchIterations; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (dist(mid) >= limit) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

void checkTime(double t, const char* where) {
  check::nonNegative(t, where, "t");
}

}  // namespace

void PredictionOptions::validate() const {
  constexpr const char* kWhere = "PredictionOptions";
  check::that(!times_s.empty() && times_s.size() <= kMaxTimes, kWhere, "times_s.size()",
              static_cast<double>(times_s.size()), "must be in [1, 64]");
  check::that(times_s.front() == 0.0, kWhere, "times_s[0]", times_s.front(),
              "must be 0 (the present scene counts fully)");
  for (std::size_t k = 0; k < times_s.size(); ++k) {
    const std::string field = "times_s[" + std::to_string(k) + "]";
    check::nonNegative(times_s[k], kWhere, field);
    if (k > 0) {
      check::that(times_s[k] > times_s[k - 1], kWhere, field, times_s[k],
                  "must be above the time before it (strictly increasing)");
    }
  }
  check::positive(tau_s, kWhere, "tau_s");
  check::nonNegative(heading_min_speed_mps, kWhere, "heading_min_speed_mps");
  check::nonNegative(wall_margin_m, kWhere, "wall_margin_m");
}

std::vector<Point2> predictedVelocities(const Scene& scene) {
  const std::size_t n = scene.humans.size();
  std::unordered_map<EntityId, std::size_t> human_index;
  for (std::size_t i = 0; i < n; ++i) human_index.emplace(scene.humans[i].id, i);
  std::unordered_map<EntityId, bool> is_object;
  for (const Object& o : scene.objects) is_object.emplace(o.id, true);

  Groups groups(n);
  std::vector<bool> with_object(n, false);
  for (const Interaction& link : scene.interactions) {
    const auto a = human_index.find(link.a), b = human_index.find(link.b);
    if (a != human_index.end() && b != human_index.end()) {
      groups.unite(a->second, b->second);
    } else if (a != human_index.end() && is_object.count(link.b)) {
      with_object[a->second] = true;
    } else if (b != human_index.end() && is_object.count(link.a)) {
      with_object[b->second] = true;
    }
  }
  std::vector<Point2> sum(n, Point2::Zero());
  std::vector<int> members(n, 0);
  std::vector<bool> stands(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t g = groups.find(i);
    sum[g] += Point2(scene.humans[i].vx, scene.humans[i].vy);
    ++members[g];
    if (with_object[i]) stands[g] = true;
  }
  std::vector<Point2> velocity(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t g = groups.find(i);
    velocity[i] = stands[g] ? Point2::Zero() : Point2(sum[g] / members[g]);
  }
  return velocity;
}

namespace {

/// What the prediction of a scene is, whatever t: each human's (group) velocity and the time its
/// group stops at a wall, looking up to `horizon` (horizon when it never does).
struct Motion {
  std::vector<Point2> velocity;
  std::vector<double> stop;
};

/// `with_walls` false leaves every stop at `horizon` (for t = 0, where nobody has moved yet).
Motion predictMotion(const Scene& scene, double horizon, bool with_walls,
                     const PredictionOptions& options) {
  const std::size_t n = scene.humans.size();
  Motion m{predictedVelocities(scene), std::vector<double>(n, horizon)};
  // Groups again (those of predictedVelocities: equal velocities within a group), to stop together.
  std::unordered_map<EntityId, std::size_t> human_index;
  for (std::size_t i = 0; i < n; ++i) human_index.emplace(scene.humans[i].id, i);
  Groups groups(n);
  for (const Interaction& link : scene.interactions) {
    const auto a = human_index.find(link.a), b = human_index.find(link.b);
    if (a != human_index.end() && b != human_index.end()) groups.unite(a->second, b->second);
  }
  // The time each group stops at: the earliest over its members and the walls.
  std::vector<double> group_stop(n, horizon);
  const std::size_t walls = scene.room.size() >= 3 ? scene.room.size() : 0;
  for (std::size_t i = 0; i < n && with_walls; ++i) {
    const Point2 p(scene.humans[i].x, scene.humans[i].y);
    const Point2& v = m.velocity[i];
    if (v.isZero(0.0)) continue;
    double until = horizon;
    for (std::size_t e = 0; e < walls; ++e) {
      const Point2& a = scene.room[e];
      const Point2& b = scene.room[(e + 1) % walls];
      until = std::min(until, timeToWall(p, v, a, b, options.wall_margin_m, horizon));
    }
    double& stop = group_stop[groups.find(i)];
    stop = std::min(stop, until);
  }
  for (std::size_t i = 0; i < n; ++i) m.stop[i] = group_stop[groups.find(i)];
  return m;
}

/// The scene at time t under `motion`.
Scene applyMotion(const Scene& scene, const Motion& motion, double t,
                  const PredictionOptions& options) {
  Scene out = scene;
  for (std::size_t i = 0; i < scene.humans.size(); ++i) {
    Human& h = out.humans[i];
    const Point2& v = motion.velocity[i];
    const double moved = std::min(t, motion.stop[i]);
    h.x = scene.humans[i].x + v.x() * moved;
    h.y = scene.humans[i].y + v.y() * moved;
    if (t > 0.0 && v.norm() > options.heading_min_speed_mps) h.yaw = std::atan2(v.y(), v.x());
    const bool stopped = moved < t;
    h.vx = stopped ? 0.0 : v.x();
    h.vy = stopped ? 0.0 : v.y();
  }
  return out;
}

}  // namespace

Scene predictScene(const Scene& scene, double t, const PredictionOptions& options) {
  options.validate();
  checkTime(t, "predictScene");
  if (scene.humans.empty()) return scene;
  const double horizon = std::max(t, options.times_s.back());
  return applyMotion(scene, predictMotion(scene, horizon, t != 0.0, options), t, options);
}

void predictScenes(const Scene& scene, const PredictionOptions& options, std::vector<Scene>& out) {
  options.validate();
  out.resize(options.times_s.size());
  if (scene.humans.empty()) {
    for (Scene& s : out) s = scene;
    return;
  }
  // Every t is at most the last time, so the horizon (and with it every stop) is the one
  // predictScene uses for each of them; at t = 0 the stops do not matter (nobody has moved).
  const Motion motion = predictMotion(scene, options.times_s.back(), true, options);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k] = applyMotion(scene, motion, options.times_s[k], options);
  }
}

void combinePredictedMaps(std::span<const MapF> maps, const PredictionOptions& options, MapF& out) {
  options.validate();
  if (maps.size() != options.times_s.size()) {
    throw ConfigError("combinePredictedMaps: " + std::to_string(maps.size()) + " maps for " +
                      std::to_string(options.times_s.size()) + " times");
  }
  for (std::size_t k = 0; k < maps.size(); ++k) {
    if (maps[k].rows() != kMapSize || maps[k].cols() != kMapSize) {
      throw ConfigError("combinePredictedMaps: maps[" + std::to_string(k) + "] is " +
                        std::to_string(maps[k].rows()) + " x " + std::to_string(maps[k].cols()) +
                        ", expected 73 x 73");
    }
  }
  // times_s[0] == 0 (validated): w = 1, the term is maps[0] itself, exactly.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> acc =
      maps[0].cast<double>();
  for (std::size_t k = 1; k < maps.size(); ++k) {
    const double w = std::exp(-options.times_s[k] / options.tau_s);
    const float* m = maps[k].data();
    double* a = acc.data();
    for (int c = 0; c < kMapCells; ++c) {
      const double candidate = 1.0 - w * (1.0 - static_cast<double>(m[c]));
      if (candidate < a[c]) a[c] = candidate;
    }
  }
  out = acc.cast<float>();
}

bool sameHumans(const Scene& a, const Scene& b) {
  if (a.humans.size() != b.humans.size()) return false;
  for (std::size_t i = 0; i < a.humans.size(); ++i) {
    const Human& p = a.humans[i];
    const Human& q = b.humans[i];
    if (p.id != q.id || p.x != q.x || p.y != q.y || p.yaw != q.yaw || p.vx != q.vx ||
        p.vy != q.vy) {
      return false;
    }
  }
  return true;
}

std::size_t firstWithSameHumans(std::span<const Scene> scenes, std::size_t k) {
  for (std::size_t j = 0; j < k; ++j) {
    if (sameHumans(scenes[j], scenes[k])) return j;
  }
  return k;
}

}  // namespace sngnn2d
