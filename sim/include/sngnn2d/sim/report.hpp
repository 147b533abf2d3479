// The evaluation's outputs and the two runs that write them (docs/navigation.md):
//   runSummary  one method on one scenario type: episodes.json, summary.md, plots/seed<S+k>.png
//               (what `sngnn2d navsim` does)
//   runReport   the full protocol, every method on every scenario type with the same seeds:
//               episodes.json, report.md with paired comparisons, plots/S<X>_seed<S+k>.png
//               (what `sngnn2d navsim-report` does)
// and their parts: episodes.json, the Markdown tables in the paper's form (mean (std) per metric
// per scenario type), paired comparisons, the settings paragraph and trajectory plots.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "sngnn2d/sim/navigation.hpp"

namespace sngnn2d::sim {

/// Mean and sample standard deviation (n - 1) of one metric; n = 0 gives NaN.
struct Stat {
  double mean = 0.0;
  double std = 0.0;
  int n = 0;
};
Stat statOf(const std::vector<double>& values);

/// One row of a table: one method on one scenario type.
struct BatchSummary {
  std::string method;
  std::string scenario;
  int episodes = 0;
  int reached = 0;
  int success = 0;  ///< reached with no collision
  int timeouts = 0;
  int collisions = 0;  ///< total onsets over the batch
  int human_collisions = 0;
  int walking_human_collisions = 0;  ///< included in human_collisions
  int obstacle_collisions = 0;
  /// Over the episodes that reached the goal (d_min: those that also had a human in the room).
  Stat tau, d_t, chc, d_min, si_i, si_p, si_r;
  /// Also over the episodes that reached the goal: the group metrics over those that had a human
  /// of the group (the value is NaN otherwise), ttc_min over those that were ever on a collision
  /// course (finite ttc_min).
  Stat si_i_walking, si_p_walking, si_p_standing, ttc_min, ttc_lt1, ttc_lt2;
  double social_ms = 0.0;  ///< mean per planning cycle
  double plan_ms = 0.0;
};

BatchSummary summarize(const std::vector<EpisodeResult>& results);

/// A Markdown table with one row per summary (header, then `| A | 50 | ... |`).
std::string markdownTable(const std::vector<BatchSummary>& rows);

/// The mean of `values` with its percentile bootstrap interval: `resamples` resamples of the
/// values with replacement (indices drawn with sngnn2d::Rng(seed), so the interval is the same for
/// a given seed on every machine), the mean of each, and the (1 - level) / 2 and (1 + level) / 2
/// quantiles of those means (linear interpolation between order statistics). Empty values give
/// NaN for all three.
struct BootstrapInterval {
  double mean = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  int n = 0;
};
/// @throws ConfigError when resamples < 1, level is not in (0, 1), or a value is not finite.
BootstrapInterval bootstrapMean(const std::vector<double>& values, int resamples = 2000,
                                double level = 0.95, std::uint64_t seed = 14);

/// Paired comparison of method a against method b on the episodes (same scenario and seed) that
/// both reached the goal: per metric (tau, d_t, CHC, si_i, si_p, si_r, si_p_walking,
/// si_p_standing, ttc_lt1; a pair whose difference is not finite, such as an empty group, is left
/// out of that metric) the mean of (a - b) with its 95 % percentile bootstrap interval over the
/// pairs (bootstrapMean, 2000 resamples, a seed per scenario and metric), shown as
/// `+1.2 [0.4, 2.1]`, and how often a is lower / higher, as Markdown.
std::string pairedComparison(const std::vector<EpisodeResult>& a,
                             const std::vector<EpisodeResult>& b);

/// The "Settings: ..." paragraph of summary.md and report.md (one line, ending in a newline):
/// the robot's limits, the simulation step, the replanning rate, the timeout, the goal tolerance,
/// the planner grid and its inflation, the social weight and the room sizes, with their units.
std::string settingsText(const NavOptions& options, const WorldOptions& world = {});

/// The episodes as a JSON array, one object per episode with the keys seed, tau, d_t, chc, d_min
/// (null when no human), si_i, si_p, si_r, success, collisions, then scenario, method, reached,
/// timeout, human_collisions, walking_human_collisions, obstacle_collisions, plans, plan_failures,
/// straight_line_m, social_ms, plan_ms, then si_i_walking, si_p_walking (null when no walking
/// human), si_p_standing (null when no standing human), ttc_min (null when never on a collision
/// course: +infinity), ttc_lt1, ttc_lt2 (metrics.hpp). Replaces the file atomically.
/// @throws FileError (base/file_io.hpp) when the file cannot be written.
void writeEpisodesJson(const std::vector<EpisodeResult>& results,
                       const std::filesystem::path& path);

/// Writes `text` to `path`, replacing it atomically. @throws FileError on failure.
void writeTextFile(const std::filesystem::path& path, const std::string& text);

/// A PNG of the episode's world (room, objects, standing humans with their heading, interactions,
/// the walking humans' tracks of the first run) and the robot's path of every run, one colour per
/// method, with a legend. `runs` must be episodes of `world` (same seed); may be empty.
/// @throws ConfigError when the world has no room; FileError when the PNG cannot be written.
void writeTrajectoryPng(const World& world, const std::vector<const EpisodeResult*>& runs,
                        const std::filesystem::path& path, double pixels_per_m = 60.0);

/// Episode `seed` of `scenario` again, with its trajectory kept, and its world in `world_out`:
/// the same episode runBatch ran with the same options (it is deterministic), for the plots.
/// @throws ConfigError for invalid options or scenario; whatever the method throws.
EpisodeResult rerunWithTrajectory(const std::string& scenario, std::uint64_t seed,
                                  const SocialCostSource& method, const NavOptions& options,
                                  World& world_out, const WorldOptions& world = {});

/// Progress of runSummary and runReport; either callback may be empty. Both are called from the
/// thread that called the run or from its workers, never two at once.
struct RunProgress {
  /// Before each batch: the method's name, the scenario type, the number of episodes.
  std::function<void(const std::string& method, const std::string& scenario, int episodes)> batch;
  /// After each episode: its result, the episodes of this batch done so far, the batch's size.
  std::function<void(const EpisodeResult& result, int done, int total)> episode;
};

/// What a run wrote, also returned: every episode (in the order of episodes.json) and the Markdown
/// of summary.md or report.md.
struct RunOutput {
  std::vector<EpisodeResult> episodes;
  std::string markdown;
};

/// One method on one scenario type (`sngnn2d navsim`).
struct SummarySpec {
  std::string scenario = "A";  ///< a name of scenarioNames() (world.hpp)
  int episodes = 50;           ///< episode k uses seed + k; >= 1
  std::uint64_t seed = 1;
  int jobs = 1;   ///< episodes run in parallel; results do not depend on it; >= 1
  int plots = 3;  ///< trajectory plots of the first episodes (at most `episodes`); >= 0
  WorldOptions world;
  std::string command;             ///< quoted in summary.md as "Command: `...`"; may be empty
  std::vector<std::string> notes;  ///< Markdown paragraphs put before the table, in order
};

/// Runs the batch and writes `out`/episodes.json, `out`/summary.md (title, command, notes, the
/// table, settingsText, the seeds and the wall time) and `out`/plots/seed<S+k>.png for the first
/// `plots` episodes; creates `out` (and `out`/plots when there are plots).
/// @throws ConfigError for an unusable spec or options (nothing run, nothing written);
///         FileError when an output cannot be written; whatever an episode throws.
RunOutput runSummary(const SummarySpec& spec, const SocialCostSource& method,
                     const NavOptions& options, const std::filesystem::path& out,
                     const RunProgress& progress = {});

/// The social-weight sweep of navsim-report (docs/navigation.md, "Social-weight sweep"): every
/// method at every weight and step-cost mapping on one scenario type, the report's episodes and
/// seeds.
struct SweepSpec {
  std::string scenario = "C";   ///< a name of scenarioNames()
  std::vector<double> weights;  ///< social weights; empty: no sweep; each finite and >= 0
  std::vector<StepCostMapping> mappings{StepCostMapping{}};  ///< at least one when weights are set
};

/// One (method, mapping, weight) point of a sweep and its summary.
struct SweepPoint {
  std::string method;
  std::string mapping;  ///< StepCostMapping::text()
  double weight = 0.0;
  BatchSummary summary;
};

/// The mean vertical distance (y - reference(x)) of `points` from the piecewise-linear curve
/// through `reference` (sorted by x here; equal x are averaged), over the points whose x lies
/// inside the reference's x range; `used` (when not null) receives how many did. NaN when the
/// reference has fewer than two distinct x or no point falls inside its range.
double meanGapToCurve(const std::vector<std::pair<double, double>>& reference,
                      const std::vector<std::pair<double, double>>& points, int* used = nullptr);

/// The Pareto view of a sweep: si_p (y) against d_t (x) of the points of one mapping, one
/// polyline per method (plot.cpp's colours), each point labelled with its w; `reference`
/// (may be empty) is drawn as a thin extra curve named `reference_name`.
/// @throws FileError when the PNG cannot be written.
void writeSweepPng(const std::vector<SweepPoint>& points, const std::vector<SweepPoint>& reference,
                   const std::string& reference_name, const std::string& title,
                   const std::filesystem::path& path);

/// The full protocol (`sngnn2d navsim-report`).
struct ReportSpec {
  std::vector<std::string> scenarios = scenarioNames();  ///< A, B, C and the walker scenarios
  int episodes = 50;  ///< per scenario type and method; episode k uses seed + k; >= 1
  std::uint64_t seed = 1;
  int jobs = 1;   ///< >= 1
  int plots = 2;  ///< plots of the first episodes of each scenario type, every method's path
  WorldOptions world;
  std::string command;             ///< quoted in report.md; may be empty
  std::vector<std::string> notes;  ///< Markdown paragraphs after the command, in order
  SweepSpec sweep;                 ///< optional: without weights the report has no sweep
};

/// Runs every method (in the given order) on every scenario type with the same seeds and writes
/// `out`/episodes.json (every episode, method by method, scenario by scenario), `out`/report.md
/// (command, notes, settingsText, seeds and wall time, a table per method, the paired comparisons
/// sngnn2d-dynamic - sngnn2d, sngnn2d-rollout - sngnn2d, sngnn2d-dynamic - gmm-vel, sngnn2d - gmm,
/// sngnn2d - gmm-vel, sngnn2d - plain, gmm-vel - gmm, gmm-vel - plain, gmm - plain
/// of the methods present, the plots) and
/// `out`/plots/S<X>_seed<S+k>.png. `methods` may be empty (the report then has no tables).
/// With spec.sweep.weights, also the sweep: every method at every weight and mapping on
/// spec.sweep.scenario, a table per method and mapping, the Pareto view
/// (`out`/sweep_<X>.png for the first mapping, `out`/sweep_<X>_<mapping>.png for the others) with
/// each method's distance from gmm's curve, and the sweep's episodes in `out`/sweep.json (the
/// episodes.json keys plus social_weight and cost_mapping). RunOutput::episodes holds the
/// report's episodes only.
/// @throws ConfigError for an unusable spec, an unknown scenario, a null method or unusable
///         options (nothing run, nothing written); FileError when an output cannot be written;
///         whatever an episode throws.
RunOutput runReport(const ReportSpec& spec, const std::vector<const SocialCostSource*>& methods,
                    const NavOptions& options, const std::filesystem::path& out,
                    const RunProgress& progress = {});

}  // namespace sngnn2d::sim
