// Simulator snapshots as dynamic scenes (snapshots.hpp).
#include "sngnn2d/sim/snapshots.hpp"

#include <cmath>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/sim/controller.hpp"
#include "sngnn2d/sim/world.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d::sim {
namespace {

/// Half the map's side [m]: a person farther than this along x or y is outside the map.
constexpr double kMapHalfM = 4.0;

bool walkerInMap(const Scene& scene, double min_speed_mps) {
  for (const Human& h : scene.humans) {
    if (std::hypot(h.vx, h.vy) > min_speed_mps && std::abs(h.x) < kMapHalfM &&
        std::abs(h.y) < kMapHalfM) {
      return true;
    }
  }
  return false;
}

}  // namespace

void SnapshotSpec::validate() const {
  constexpr const char* kWhere = "SnapshotSpec";
  check::that(episodes >= 1, kWhere, "episodes", episodes, "must be >= 1");
  check::nonNegative(first_s, kWhere, "first_s");
  check::positive(every_s, kWhere, "every_s");
  check::that(std::isfinite(duration_s) && duration_s > first_s, kWhere, "duration_s", duration_s,
              "must be above first_s");
  check::nonNegative(min_speed_mps, kWhere, "min_speed_mps");
  for (const std::string& s : scenarios) (void)scenarioSpec(s);  // throws naming the value
}

std::vector<Scene> walkerSnapshots(const SnapshotSpec& spec, const SimOptions& options) {
  spec.validate();
  options.validate();
  const std::vector<std::string>& names = spec.scenarios.empty() ? scenarioNames() : spec.scenarios;
  const TrackerOptions tracker;
  std::vector<Scene> out;
  for (const std::string& name : names) {
    const ScenarioSpec scenario = scenarioSpec(name);
    for (int k = 0; k < spec.episodes; ++k) {
      const std::uint64_t seed = spec.seed + static_cast<std::uint64_t>(k);
      const World world = generateWorld(seed, scenario, options.world);
      Simulator sim(world, options);
      const std::vector<Point2> line{world.robot_start, world.robot_goal};
      // Snapshot times as step counts, so that no rounding of accumulated time skips one.
      const auto steps = [&](double t) { return std::llround(t / options.dt_s); };
      const long long first = steps(spec.first_s), period = std::max(1LL, steps(spec.every_s));
      const long long last = steps(spec.duration_s);
      for (long long n = 0; n <= last; ++n) {
        if (n >= first && (n - first) % period == 0) {
          Scene scene = sim.scene();
          if (walkerInMap(scene, spec.min_speed_mps)) {
            scene.identifier = "sim-" + name + "-" + std::to_string(seed) + "-" +
                               std::to_string(std::llround(sim.time() * 10.0));
            out.push_back(std::move(scene));
          }
        }
        if (n < last) sim.step(trackPath(sim.robot(), line, options.robot, tracker));
      }
    }
  }
  return out;
}

}  // namespace sngnn2d::sim
