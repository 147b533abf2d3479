#include "sngnn2d/sim/report.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::sim {

Stat statOf(const std::vector<double>& values) {
  Stat s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) {
    s.mean = s.std = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / s.n;
  double sq = 0.0;
  for (double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = s.n > 1 ? std::sqrt(sq / (s.n - 1)) : 0.0;
  return s;
}

BatchSummary summarize(const std::vector<EpisodeResult>& results) {
  BatchSummary b;
  if (!results.empty()) {
    b.method = results.front().method;
    b.scenario = results.front().scenario;
  }
  b.episodes = static_cast<int>(results.size());
  std::vector<double> tau, dt, chc, dmin, si_i, si_p, si_r;
  std::vector<double> si_i_w, si_p_w, si_p_s, ttc_min, ttc1, ttc2;
  auto addFinite = [](std::vector<double>& to, double v) {
    if (std::isfinite(v)) to.push_back(v);
  };
  double social = 0.0, plan = 0.0;
  for (const EpisodeResult& r : results) {
    b.reached += r.reached ? 1 : 0;
    b.success += r.success ? 1 : 0;
    b.timeouts += r.timeout ? 1 : 0;
    b.collisions += r.collisions.total();
    b.human_collisions += r.collisions.humans;
    b.walking_human_collisions += r.collisions.walking_humans;
    b.obstacle_collisions += r.collisions.obstacles;
    social += r.social_ms_mean;
    plan += r.plan_ms_mean;
    if (!r.reached) continue;
    tau.push_back(r.metrics.tau);
    dt.push_back(r.metrics.d_t);
    chc.push_back(r.metrics.chc);
    if (std::isfinite(r.metrics.d_min)) dmin.push_back(r.metrics.d_min);
    si_i.push_back(r.metrics.si_i);
    si_p.push_back(r.metrics.si_p);
    si_r.push_back(r.metrics.si_r);
    addFinite(si_i_w, r.metrics.si_i_walking);
    addFinite(si_p_w, r.metrics.si_p_walking);
    addFinite(si_p_s, r.metrics.si_p_standing);
    addFinite(ttc_min, r.metrics.ttc_min);
    ttc1.push_back(r.metrics.ttc_lt1);
    ttc2.push_back(r.metrics.ttc_lt2);
  }
  b.tau = statOf(tau);
  b.d_t = statOf(dt);
  b.chc = statOf(chc);
  b.d_min = statOf(dmin);
  b.si_i = statOf(si_i);
  b.si_p = statOf(si_p);
  b.si_r = statOf(si_r);
  b.si_i_walking = statOf(si_i_w);
  b.si_p_walking = statOf(si_p_w);
  b.si_p_standing = statOf(si_p_s);
  b.ttc_min = statOf(ttc_min);
  b.ttc_lt1 = statOf(ttc1);
  b.ttc_lt2 = statOf(ttc2);
  if (!results.empty()) {
    b.social_ms = social / results.size();
    b.plan_ms = plan / results.size();
  }
  return b;
}

namespace {

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string signedFmt(double v, int decimals) {
  std::string t = fmt(v, decimals);
  if (std::isfinite(v) && t[0] != '-') t = "+" + t;
  return t;
}

std::string cell(const Stat& s, int decimals) {
  if (s.n == 0) return "-";
  return fmt(s.mean, decimals) + " (" + fmt(s.std, decimals) + ")";
}

}  // namespace

std::string markdownTable(const std::vector<BatchSummary>& rows) {
  std::ostringstream out;
  out << "| method | scenario | episodes | reached | success | collisions (standing / walking / "
         "obstacle) | "
         "timeouts | tau (s) | d_t (m) | CHC (rad) | d_min (m) | si_i (%) | si_p (%) | si_r (%) | "
         "si_i walking (%) | si_p walking (%) | si_p standing (%) | TTC min (s) | TTC < 1 s (%) | "
         "TTC < 2 s (%) | ms per cycle (map / plan) |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const BatchSummary& b : rows) {
    out << "| " << b.method << " | S_" << b.scenario << " | " << b.episodes << " | " << b.reached
        << " | " << b.success << " | " << b.collisions << " ("
        << b.human_collisions - b.walking_human_collisions << " / " << b.walking_human_collisions
        << " / " << b.obstacle_collisions << ") | " << b.timeouts << " | " << cell(b.tau, 2)
        << " | " << cell(b.d_t, 2) << " | " << cell(b.chc, 2) << " | " << cell(b.d_min, 2) << " | "
        << cell(b.si_i, 1) << " | " << cell(b.si_p, 1) << " | " << cell(b.si_r, 1) << " | "
        << cell(b.si_i_walking, 1) << " | " << cell(b.si_p_walking, 1) << " | "
        << cell(b.si_p_standing, 1) << " | " << cell(b.ttc_min, 2) << " | " << cell(b.ttc_lt1, 1)
        << " | " << cell(b.ttc_lt2, 1) << " | " << fmt(b.social_ms, 2) << " / " << fmt(b.plan_ms, 2)
        << " |\n";
  }
  return out.str();
}

BootstrapInterval bootstrapMean(const std::vector<double>& values, int resamples, double level,
                                std::uint64_t seed) {
  constexpr const char* kWhere = "bootstrapMean";
  check::that(resamples >= 1, kWhere, "resamples", resamples, "must be >= 1");
  check::that(std::isfinite(level) && level > 0.0 && level < 1.0, kWhere, "level", level,
              "must be in (0, 1)");
  for (double v : values) check::that(std::isfinite(v), kWhere, "values[]", v, "must be finite");
  BootstrapInterval out;
  out.n = static_cast<int>(values.size());
  if (values.empty()) {
    out.mean = out.lo = out.hi = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.mean = statOf(values).mean;
  Rng rng(seed);
  const int n = out.n;
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& m : means) {
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += values[static_cast<std::size_t>(rng.uniformInt(n))];
    m = sum / n;
  }
  std::sort(means.begin(), means.end());
  const auto quantile = [&](double q) {
    const double pos = q * (resamples - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, means.size() - 1);
    return means[i] + (pos - static_cast<double>(i)) * (means[j] - means[i]);
  };
  out.lo = quantile(0.5 * (1.0 - level));
  out.hi = quantile(0.5 * (1.0 + level));
  return out;
}

std::string pairedComparison(const std::vector<EpisodeResult>& a,
                             const std::vector<EpisodeResult>& b) {
  std::map<std::pair<std::string, std::uint64_t>, const EpisodeResult*> by_key;
  for (const EpisodeResult& r : b) by_key[{r.scenario, r.seed}] = &r;
  struct Acc {
    std::vector<double> diff;
    int lower = 0;
    int higher = 0;
  };
  std::map<std::string, std::map<std::string, Acc>> acc;  // scenario -> metric -> differences
  std::map<std::string, int> pairs;
  constexpr int kMetrics = 9;
  const char* names[kMetrics] = {"tau",  "d_t",          "chc",           "si_i",   "si_p",
                                 "si_r", "si_p_walking", "si_p_standing", "ttc_lt1"};
  const auto values = [](const EpisodeMetrics& m) {
    return std::array<double, kMetrics>{m.tau,  m.d_t,          m.chc,           m.si_i,   m.si_p,
                                        m.si_r, m.si_p_walking, m.si_p_standing, m.ttc_lt1};
  };
  for (const EpisodeResult& ra : a) {
    const auto it = by_key.find({ra.scenario, ra.seed});
    if (it == by_key.end() || !ra.reached || !it->second->reached) continue;
    const EpisodeResult& rb = *it->second;
    ++pairs[ra.scenario];
    const std::array<double, kMetrics> va = values(ra.metrics);
    const std::array<double, kMetrics> vb = values(rb.metrics);
    for (int m = 0; m < kMetrics; ++m) {
      Acc& x = acc[ra.scenario][names[m]];
      if (!std::isfinite(va[m] - vb[m])) continue;  // an empty group (NaN)
      x.diff.push_back(va[m] - vb[m]);
      if (va[m] < vb[m] - 1e-9) ++x.lower;
      if (va[m] > vb[m] + 1e-9) ++x.higher;
    }
  }
  const std::string an = a.empty() ? "a" : a.front().method;
  const std::string bn = b.empty() ? "b" : b.front().method;
  std::ostringstream out;
  out << "Paired: " << an << " minus " << bn
      << " on the episodes both reached; mean difference [95 % bootstrap interval over the "
         "pairs, 2000 resamples], then how often "
      << an << " is lower / higher.\n\n";
  out << "| scenario | pairs | tau (s) | d_t (m) | CHC (rad) | si_i (%) | si_p (%) | si_r (%) | "
         "si_p walking (%) | si_p standing (%) | TTC < 1 s (%) |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [scenario, metrics] : acc) {
    out << "| S_" << scenario << " | " << pairs[scenario];
    for (int m = 0; m < kMetrics; ++m) {
      const Acc& x = metrics.at(names[m]);
      // One deterministic stream per scenario and metric.
      std::uint64_t scenario_hash = 0;
      for (const char ch : scenario) scenario_hash = splitmix64(scenario_hash ^ ch);
      const BootstrapInterval ci =
          bootstrapMean(x.diff, 2000, 0.95, streamSeed(scenario_hash, static_cast<unsigned>(m)));
      const bool percent = names[m][0] == 's' || std::string_view(names[m]) == "ttc_lt1";
      const int dec = percent ? 1 : 2;
      if (ci.n == 0) {
        out << " | -";
        continue;
      }
      out << " | " << signedFmt(ci.mean, dec) << " [" << fmt(ci.lo, dec) << ", " << fmt(ci.hi, dec)
          << "]; " << x.lower << " / " << x.higher;
    }
    out << " |\n";
  }
  return out.str();
}

void writeTextFile(const std::filesystem::path& path, const std::string& text) {
  writeFileAtomic(path, std::string_view(text));
}

namespace {

nlohmann::ordered_json episodeJson(const EpisodeResult& r) {
  {
    nlohmann::ordered_json e;
    e["seed"] = r.seed;
    e["tau"] = r.metrics.tau;
    e["d_t"] = r.metrics.d_t;
    e["chc"] = r.metrics.chc;
    if (std::isfinite(r.metrics.d_min)) {
      e["d_min"] = r.metrics.d_min;
    } else {
      e["d_min"] = nullptr;
    }
    e["si_i"] = r.metrics.si_i;
    e["si_p"] = r.metrics.si_p;
    e["si_r"] = r.metrics.si_r;
    e["success"] = r.success;
    e["collisions"] = r.collisions.total();
    e["scenario"] = r.scenario;
    e["method"] = r.method;
    e["reached"] = r.reached;
    e["timeout"] = r.timeout;
    e["human_collisions"] = r.collisions.humans;
    e["walking_human_collisions"] = r.collisions.walking_humans;
    e["obstacle_collisions"] = r.collisions.obstacles;
    e["plans"] = r.plans;
    e["plan_failures"] = r.plan_failures;
    e["straight_line_m"] = r.straight_line_m;
    e["social_ms"] = r.social_ms_mean;
    e["plan_ms"] = r.plan_ms_mean;
    // The walker metrics (metrics.hpp); non-finite values (an empty group, never on a collision
    // course) are null.
    const auto number = [](double v) {
      return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
    };
    e["si_i_walking"] = number(r.metrics.si_i_walking);
    e["si_p_walking"] = number(r.metrics.si_p_walking);
    e["si_p_standing"] = number(r.metrics.si_p_standing);
    e["ttc_min"] = number(r.metrics.ttc_min);
    e["ttc_lt1"] = r.metrics.ttc_lt1;
    e["ttc_lt2"] = r.metrics.ttc_lt2;
    return e;
  }
}

}  // namespace

void writeEpisodesJson(const std::vector<EpisodeResult>& results,
                       const std::filesystem::path& path) {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (const EpisodeResult& r : results) array.push_back(episodeJson(r));
  writeTextFile(path, array.dump(1) + "\n");
}

double meanGapToCurve(const std::vector<std::pair<double, double>>& reference,
                      const std::vector<std::pair<double, double>>& points, int* used) {
  if (used != nullptr) *used = 0;
  // Sorted by x, equal x averaged.
  std::vector<std::pair<double, double>> ref(reference);
  std::sort(ref.begin(), ref.end());
  std::vector<std::pair<double, double>> curve;
  for (std::size_t i = 0; i < ref.size();) {
    std::size_t j = i;
    double sum = 0.0;
    while (j < ref.size() && ref[j].first == ref[i].first) sum += ref[j++].second;
    curve.emplace_back(ref[i].first, sum / static_cast<double>(j - i));
    i = j;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (curve.size() < 2) return nan;
  double sum = 0.0;
  int n = 0;
  for (const auto& [x, y] : points) {
    if (!std::isfinite(x) || !std::isfinite(y) || x < curve.front().first ||
        x > curve.back().first) {
      continue;
    }
    std::size_t k = 1;
    while (k + 1 < curve.size() && curve[k].first < x) ++k;
    const auto& a = curve[k - 1];
    const auto& b = curve[k];
    const double t = (x - a.first) / (b.first - a.first);
    sum += y - (a.second + t * (b.second - a.second));
    ++n;
  }
  if (used != nullptr) *used = n;
  return n > 0 ? sum / n : nan;
}

std::string settingsText(const NavOptions& o, const WorldOptions& w) {
  std::ostringstream s;
  s << "Settings: robot radius " << o.sim.robot.radius_m << " m, max speed "
    << o.sim.robot.max_speed_mps << " m/s, accel " << o.sim.robot.max_accel_mps2
    << " m/s^2, max turn rate " << o.sim.robot.max_angular_speed_rps << " rad/s; simulation step "
    << o.sim.dt_s << " s; replanning at " << o.control_rate_hz << " Hz; timeout " << o.timeout_s
    << " s; goal tolerance " << o.goal_tolerance_m << " m; planner grid " << o.planner_resolution_m
    << " m, walls and objects inflated by " << o.sim.robot.radius_m + o.inflation_margin_m
    << " m; step cost length * (1 + " << o.social_weight << " * social cost)";
  if (o.cost_mapping.kind != StepCostMapping::Kind::Linear) {
    s << " with the social cost mapped by " << o.cost_mapping.text();
  }
  s << "; rooms " << w.room_side_min_m << " to " << w.room_side_max_m
    << " m a side, L-shaped with probability " << w.l_shape_probability
    << ". Metrics over the episodes that reached the goal; distances from the robot's body ("
    << o.metrics.body_offset_m << " m radius) to human centres. success = reached with no "
    << "collision.\n";
  return s.str();
}

EpisodeResult rerunWithTrajectory(const std::string& scenario, std::uint64_t seed,
                                  const SocialCostSource& method, const NavOptions& options,
                                  World& world_out, const WorldOptions& world) {
  // The world options runBatch uses: the reachability check with the robot's own inflation.
  WorldOptions wo = world;
  wo.robot_planner_inflation_m = options.sim.robot.radius_m + options.inflation_margin_m;
  world_out = generateWorld(seed, scenarioSpec(scenario), wo);
  NavOptions o = options;
  o.keep_trajectory = true;
  o.sim.world = wo;
  return runEpisode(world_out, method, o);
}

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// create_directories with the failure as FileError naming the run and the folder.
void makeFolder(const char* where, const std::filesystem::path& folder) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) {
    throw FileError(std::string(where) + ": cannot create the folder " + folder.string() + ": " +
                    error.message());
  }
}

/// The checks both runs share: counts of episodes, jobs and plots.
void checkCounts(const char* where, int episodes, int jobs, int plots) {
  check::that(episodes >= 1, where, "episodes", episodes, "must be >= 1");
  check::that(jobs >= 1, where, "jobs", jobs, "must be >= 1");
  check::that(plots >= 0, where, "plots", plots, "must be >= 0");
}

/// The note after settingsText when a walker scenario is run: its rooms are not the ones
/// settingsText describes.
std::string walkerScenarioNote(const std::vector<std::string>& scenarios) {
  for (const std::string& name : scenarios) {
    if (scenarioSpec(name).layout != ScenarioLayout::Room) {
      return "The walker scenarios (headon, crossing, overtake) lay out their own corridors and "
             "rooms, one walker and no objects (docs/navigation.md, \"Walker scenarios\").\n";
    }
  }
  return "";
}

/// runBatch with the run's progress callbacks.
std::vector<EpisodeResult> runOneBatch(const std::string& scenario, int episodes,
                                       std::uint64_t seed, int jobs, const WorldOptions& world,
                                       const SocialCostSource& method, const NavOptions& options,
                                       const RunProgress& progress) {
  BatchSpec batch;
  batch.scenario = scenario;
  batch.episodes = episodes;
  batch.seed = seed;
  batch.jobs = jobs;
  batch.world = world;
  if (progress.batch) progress.batch(method.name(), scenario, episodes);
  int done = 0;  // runBatch serialises its progress calls
  ProgressCallback on_episode;
  if (progress.episode) {
    on_episode = [&](const EpisodeResult& r) { progress.episode(r, ++done, episodes); };
  }
  return runBatch(batch, method, options, on_episode);
}

/// A mapping's text as a file-name part: "power:2" -> "power2".
std::string fileTag(const std::string& text) {
  std::string t;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') t += c;
  }
  return t;
}

std::vector<std::pair<double, double>> paretoXY(const std::vector<SweepPoint>& points) {
  std::vector<std::pair<double, double>> xy;
  for (const SweepPoint& p : points) xy.emplace_back(p.summary.d_t.mean, p.summary.si_p.mean);
  return xy;
}

/// The judgement of one curve against a reference curve, as a sentence part.
std::string gapText(const std::vector<SweepPoint>& curve, const std::vector<SweepPoint>& ref,
                    const std::string& ref_name) {
  // w = 0 makes every method plain: that point is the same for all and is left out.
  std::vector<SweepPoint> weighted;
  for (const SweepPoint& p : curve) {
    if (p.weight > 0.0) weighted.push_back(p);
  }
  int used = 0;
  const double gap = meanGapToCurve(paretoXY(ref), paretoXY(weighted), &used);
  if (!std::isfinite(gap)) return "no point with w > 0 inside " + ref_name + "'s d_t range";
  const char* verdict = std::abs(gap) <= 1.0 ? "on" : gap > 0.0 ? "above" : "below";
  return std::string(verdict) + " " + ref_name + "'s curve: " + signedFmt(gap, 1) +
         " points of si_p at the same d_t (mean over " + std::to_string(used) + " of its " +
         std::to_string(weighted.size()) + " points with w > 0 inside that curve's d_t range)";
}

/// The sweep of runReport: runs it, writes sweep.json and the PNGs, returns the Markdown section.
std::string runSweep(const ReportSpec& spec, const std::vector<const SocialCostSource*>& methods,
                     const NavOptions& options, const std::filesystem::path& out,
                     const RunProgress& progress) {
  const SweepSpec& sw = spec.sweep;
  const auto t0 = Clock::now();
  nlohmann::ordered_json json = nlohmann::ordered_json::array();
  std::vector<SweepPoint> points;
  for (const StepCostMapping& mapping : sw.mappings) {
    for (const SocialCostSource* method : methods) {
      for (double w : sw.weights) {
        NavOptions o = options;
        o.social_weight = w;
        o.cost_mapping = mapping;
        const auto results = runOneBatch(sw.scenario, spec.episodes, spec.seed, spec.jobs,
                                         spec.world, *method, o, progress);
        points.push_back({method->name(), mapping.text(), w, summarize(results)});
        for (const EpisodeResult& r : results) {
          nlohmann::ordered_json e = episodeJson(r);
          e["social_weight"] = w;
          e["cost_mapping"] = mapping.text();
          json.push_back(std::move(e));
        }
      }
    }
  }
  writeTextFile(out / "sweep.json", json.dump(1) + "\n");
  const double seconds = secondsSince(t0);

  const auto curveOf = [&](const std::string& method, const std::string& mapping) {
    std::vector<SweepPoint> c;
    for (const SweepPoint& p : points) {
      if (p.method == method && p.mapping == mapping) c.push_back(p);
    }
    return c;
  };
  std::string gmm_reference_mapping;
  for (const StepCostMapping& m : sw.mappings) {
    if (!curveOf("gmm", m.text()).empty() &&
        (gmm_reference_mapping.empty() || m.kind == StepCostMapping::Kind::Linear)) {
      gmm_reference_mapping = m.text();
    }
  }
  const std::vector<SweepPoint> gmm_ref = gmm_reference_mapping.empty()
                                              ? std::vector<SweepPoint>{}
                                              : curveOf("gmm", gmm_reference_mapping);
  const std::string gmm_ref_name = "gmm (" + gmm_reference_mapping + ")";

  std::ostringstream md;
  md << "## Social-weight sweep on S_" << sw.scenario << "\n\n";
  md << "Every method at w =";
  for (std::size_t k = 0; k < sw.weights.size(); ++k) {
    md << (k == 0 ? " " : ", ") << sw.weights[k];
  }
  md << " with the step-cost mapping(s)";
  for (std::size_t k = 0; k < sw.mappings.size(); ++k) {
    md << (k == 0 ? " " : ", ") << sw.mappings[k].text();
  }
  md << ", episodes " << spec.seed << " to " << spec.seed + spec.episodes - 1
     << " (the same for every point), " << std::fixed << std::setprecision(0) << seconds
     << " s wall time. Mean (std) over the episodes that reached the goal; the episodes are in "
        "sweep.json.\n\n";
  md.unsetf(std::ios::fixed);
  md << std::setprecision(6);
  for (const StepCostMapping& mapping : sw.mappings) {
    const std::string mt = mapping.text();
    for (const SocialCostSource* method : methods) {
      md << "### " << method->name() << ", " << mt << "\n\n";
      md << "| w | reached | success | d_t (m) | tau (s) | si_i (%) | si_p (%) | si_r (%) |\n";
      md << "|---|---|---|---|---|---|---|---|\n";
      for (const SweepPoint& p : curveOf(method->name(), mt)) {
        const BatchSummary& b = p.summary;
        md << "| " << p.weight << " | " << b.reached << " | " << b.success << " | "
           << cell(b.d_t, 2) << " | " << cell(b.tau, 2) << " | " << cell(b.si_i, 1) << " | "
           << cell(b.si_p, 1) << " | " << cell(b.si_r, 1) << " |\n";
      }
      md << "\n";
    }
  }
  md << "### Pareto view: si_p against d_t\n\n";
  md << "Each method's points (d_t, si_p), one per w, against gmm's piecewise-linear curve through "
        "its own points: the mean vertical distance in si_p over the method's points whose d_t "
        "lies inside gmm's d_t range, leaving out w = 0 (every method is then plain); within 1 "
        "point "
        "is \"on\" the curve, more is \"above\" (more intrusion for the same path length) or "
        "\"below\".\n\n";
  for (const StepCostMapping& mapping : sw.mappings) {
    const std::string mt = mapping.text();
    const bool first = mt == sw.mappings.front().text();
    const std::string name = "sweep_" + sw.scenario + (first ? "" : "_" + fileTag(mt)) + ".png";
    std::vector<SweepPoint> these;
    for (const SweepPoint& p : points) {
      if (p.mapping == mt) these.push_back(p);
    }
    const bool extra_ref = !gmm_ref.empty() && gmm_reference_mapping != mt;
    writeSweepPng(these, extra_ref ? gmm_ref : std::vector<SweepPoint>{}, gmm_ref_name,
                  "S_" + sw.scenario + ", step-cost mapping " + mt, out / name);
    md << "![sweep S_" << sw.scenario << " " << mt << "](" << name << ")\n\n";
    for (const SocialCostSource* method : methods) {
      const std::string m = method->name();
      if (m == "gmm" && mt == gmm_reference_mapping) continue;
      if (gmm_ref.empty()) continue;
      md << "- " << m << " (" << mt << "): " << gapText(curveOf(m, mt), gmm_ref, gmm_ref_name);
      const std::vector<SweepPoint> same = curveOf("gmm", mt);
      if (extra_ref && !same.empty() && m != "gmm") {
        md << "; against gmm (" << mt << "): " << gapText(curveOf(m, mt), same, "gmm (" + mt + ")");
      }
      md << ".\n";
    }
    if (gmm_ref.empty()) md << "- (gmm not in the sweep: no reference curve)\n";
    md << "\n";
  }
  return md.str();
}

}  // namespace

RunOutput runSummary(const SummarySpec& spec, const SocialCostSource& method,
                     const NavOptions& options, const std::filesystem::path& out,
                     const RunProgress& progress) {
  checkCounts("runSummary", spec.episodes, spec.jobs, spec.plots);
  (void)scenarioSpec(spec.scenario);
  options.validate();
  spec.world.validate();
  makeFolder("runSummary", out);
  RunOutput output;
  const auto t0 = Clock::now();
  output.episodes = runOneBatch(spec.scenario, spec.episodes, spec.seed, spec.jobs, spec.world,
                                method, options, progress);
  const double seconds = secondsSince(t0);
  writeEpisodesJson(output.episodes, out / "episodes.json");

  std::ostringstream md;
  md << "# navsim: " << method.name() << " on S_" << spec.scenario << "\n\n";
  if (!spec.command.empty()) md << "Command: `" << spec.command << "`\n\n";
  for (const std::string& note : spec.notes) md << note << "\n\n";
  md << markdownTable({summarize(output.episodes)}) << "\n";
  md << settingsText(options, spec.world) << walkerScenarioNote({spec.scenario}) << "\n";
  md << "Episodes " << spec.seed << " to " << spec.seed + spec.episodes - 1 << " (seed S + k), "
     << std::fixed << std::setprecision(1) << seconds << " s wall time with " << spec.jobs
     << " job(s).\n";
  const int plots = std::min(spec.plots, spec.episodes);
  if (plots > 0) {
    makeFolder("runSummary", out / "plots");
    md << "\nTrajectory plots:\n\n";
    for (int k = 0; k < plots; ++k) {
      const std::uint64_t seed = spec.seed + static_cast<std::uint64_t>(k);
      World world;
      const EpisodeResult r =
          rerunWithTrajectory(spec.scenario, seed, method, options, world, spec.world);
      const std::string name = "plots/seed" + std::to_string(seed) + ".png";
      writeTrajectoryPng(world, {&r}, out / name);
      md << "![seed " << seed << "](" << name << ")\n";
    }
  }
  output.markdown = md.str();
  writeTextFile(out / "summary.md", output.markdown);
  return output;
}

RunOutput runReport(const ReportSpec& spec, const std::vector<const SocialCostSource*>& methods,
                    const NavOptions& options, const std::filesystem::path& out,
                    const RunProgress& progress) {
  checkCounts("runReport", spec.episodes, spec.jobs, spec.plots);
  for (const std::string& s : spec.scenarios) (void)scenarioSpec(s);
  for (std::size_t k = 0; k < methods.size(); ++k) {
    if (methods[k] == nullptr) {
      throw ConfigError("runReport: methods[" + std::to_string(k) + "] is null");
    }
  }
  options.validate();
  spec.world.validate();
  if (!spec.sweep.weights.empty()) {
    (void)scenarioSpec(spec.sweep.scenario);
    for (double w : spec.sweep.weights) {
      check::nonNegative(w, "runReport", "sweep.weights[]");
    }
    check::that(!spec.sweep.mappings.empty(), "runReport", "sweep.mappings.size()", 0.0,
                "must be >= 1 when sweep.weights are given");
    for (const StepCostMapping& m : spec.sweep.mappings) m.validate();
  }
  makeFolder("runReport", out / "plots");
  RunOutput output;
  const auto t0 = Clock::now();
  std::map<std::string, std::vector<EpisodeResult>> by_method;
  std::map<std::string, std::vector<BatchSummary>> summaries;
  for (const SocialCostSource* method : methods) {
    for (const std::string& scenario : spec.scenarios) {
      auto results = runOneBatch(scenario, spec.episodes, spec.seed, spec.jobs, spec.world, *method,
                                 options, progress);
      summaries[method->name()].push_back(summarize(results));
      for (auto& r : results) {
        by_method[method->name()].push_back(r);
        output.episodes.push_back(std::move(r));
      }
    }
  }
  const double seconds = secondsSince(t0);
  writeEpisodesJson(output.episodes, out / "episodes.json");

  std::ostringstream md;
  md << "# Navigation evaluation\n\n";
  if (!spec.command.empty()) md << "Command: `" << spec.command << "`\n\n";
  for (const std::string& n : spec.notes) md << n << "\n\n";
  md << settingsText(options, spec.world) << walkerScenarioNote(spec.scenarios) << "\n";
  md << "Episodes " << spec.seed << " to " << spec.seed + spec.episodes - 1
     << " of each scenario type, the same for every method. Wall time " << std::fixed
     << std::setprecision(0) << seconds << " s with " << spec.jobs << " job(s).\n\n";
  for (const SocialCostSource* method : methods) {
    md << "## " << method->name() << "\n\n" << markdownTable(summaries[method->name()]) << "\n";
  }
  const auto have = [&](const std::string& m) { return by_method.count(m) > 0; };
  // The velocity-aware methods against the static model first: issue 14's success criterion.
  const std::pair<const char*, const char*> pairs[] = {{"sngnn2d-dynamic", "sngnn2d"},
                                                       {"sngnn2d-rollout", "sngnn2d"},
                                                       {"sngnn2d-dynamic", "gmm-vel"},
                                                       {"sngnn2d", "gmm"},
                                                       {"sngnn2d", "gmm-vel"},
                                                       {"sngnn2d", "plain"},
                                                       {"gmm-vel", "gmm"},
                                                       {"gmm-vel", "plain"},
                                                       {"gmm", "plain"}};
  bool any_pair = false;
  for (const auto& [a, b] : pairs) {
    if (!have(a) || !have(b)) continue;
    if (!any_pair) md << "## Paired comparisons\n\n";
    any_pair = true;
    md << pairedComparison(by_method[a], by_method[b]) << "\n";
  }
  const int plots = std::min(spec.plots, spec.episodes);
  if (plots > 0 && !methods.empty()) {
    md << "## Trajectories\n\n";
    for (const std::string& scenario : spec.scenarios) {
      for (int k = 0; k < plots; ++k) {
        const std::uint64_t seed = spec.seed + static_cast<std::uint64_t>(k);
        World world;
        std::vector<EpisodeResult> runs;
        for (const SocialCostSource* method : methods) {
          runs.push_back(rerunWithTrajectory(scenario, seed, *method, options, world, spec.world));
        }
        std::vector<const EpisodeResult*> ptrs;
        for (const auto& r : runs) ptrs.push_back(&r);
        const std::string name = "plots/S" + scenario + "_seed" + std::to_string(seed) + ".png";
        writeTrajectoryPng(world, ptrs, out / name);
        md << "![S_" << scenario << " seed " << seed << "](" << name << ")\n";
      }
    }
  }
  if (!spec.sweep.weights.empty()) md << runSweep(spec, methods, options, out, progress);
  output.markdown = md.str();
  writeTextFile(out / "report.md", output.markdown);
  return output;
}

}  // namespace sngnn2d::sim
