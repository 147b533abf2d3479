// The runs behind `sngnn2d navsim` and `navsim-report` (report.hpp: runSummary, runReport,
// settingsText, rerunWithTrajectory), method selection (navigation.hpp: makeMethod,
// loadNavigationEngine) and runBatch's threads, called as a library.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/sim/navigation.hpp"
#include "sngnn2d/sim/report.hpp"

namespace fs = std::filesystem;
namespace sim = sngnn2d::sim;

namespace {

/// A fresh, empty folder for one test, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("sngnn2d_sim_report_" + name + "_" +
               std::to_string(::testing::UnitTest::GetInstance()->random_seed()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::shared_ptr<const sngnn2d::Engine> randomEngine() {  // untrained, made here
  return std::make_shared<const sngnn2d::Engine>(
      sngnn2d::initRandomModel(sngnn2d::ArchitectureOptions{}, 2024));
}

sim::NavOptions fastOptions() {
  sim::NavOptions o;
  o.keep_trajectory = false;
  o.timeout_s = 30.0;
  return o;
}

/// A method that fails on every scene.
class FailingMethod final : public sim::SocialCostSource {
 public:
  std::string name() const override { return "failing"; }
  bool socialCost(const sngnn2d::Scene&, sngnn2d::MapF&) const override {
    throw std::runtime_error("FailingMethod: no map");
  }
};

}  // namespace

TEST(SimMethods, MakeMethodByName) {
  EXPECT_EQ(sim::methodNames(), (std::vector<std::string>{"plain", "gmm", "gmm-vel", "sngnn2d",
                                                          "sngnn2d-dynamic", "sngnn2d-rollout"}));
  const auto engine = randomEngine();
  for (const std::string& name : sim::methodNames()) {
    // sngnn2d-dynamic needs a velocity-aware model (test_navigation,
    // LearnedMethodsTakeTheModelOfTheirKind).
    if (name == "sngnn2d-dynamic") continue;
    const auto method = sim::makeMethod(name, engine);
    ASSERT_NE(method, nullptr);
    EXPECT_EQ(method->name(), name);
  }
  sngnn2d::Scene scene;
  scene.humans.push_back({1, 1.0, 0.0, 0.0, 0.0, 0.0});
  sngnn2d::MapF cost(sngnn2d::kMapSize, sngnn2d::kMapSize);
  EXPECT_FALSE(sim::makeMethod("plain")->socialCost(scene, cost));  // walls only
  ASSERT_TRUE(sim::makeMethod("gmm")->socialCost(scene, cost));
  EXPECT_GT(cost.maxCoeff(), 0.5F);  // a person 1 m ahead
  ASSERT_TRUE(sim::makeMethod("gmm-vel")->socialCost(scene, cost));
  EXPECT_GT(cost.maxCoeff(), 0.5F);
  EXPECT_LE(cost.maxCoeff(), 1.0F);
  ASSERT_TRUE(sim::makeMethod("sngnn2d", engine)->socialCost(scene, cost));
  EXPECT_GE(cost.minCoeff(), 0.0F);
  EXPECT_LE(cost.maxCoeff(), 1.0F);
}

TEST(SimMethods, MakeMethodErrorsNameTheProblem) {
  try {
    (void)sim::makeMethod("nope");
    FAIL() << "no exception";
  } catch (const sngnn2d::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("makeMethod: method = 'nope'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)sim::makeMethod("sngnn2d"), sngnn2d::ConfigError);  // no engine
  EXPECT_THROW((void)sim::makeMethod("SNGNN2D", randomEngine()), sngnn2d::ConfigError);
  sngnn2d::ArchitectureOptions one_d;
  one_d.kind = sngnn2d::ModelKind::Score1D;
  const auto engine_1d =
      std::make_shared<const sngnn2d::Engine>(sngnn2d::initRandomModel(one_d, 1));
  EXPECT_THROW((void)sim::makeMethod("sngnn2d", engine_1d), sngnn2d::ConfigError);
  EXPECT_NO_THROW((void)sim::makeMethod("gmm", engine_1d));  // ignores the engine
}

TEST(SimMethods, LoadNavigationEngine) {
  const TempDir dir("load");
  const fs::path map2d = dir.path() / "map.model";
  const fs::path score1d = dir.path() / "score.model";
  sngnn2d::saveModel(sngnn2d::initRandomModel(sngnn2d::ArchitectureOptions{}, 3), map2d);
  sngnn2d::ArchitectureOptions one_d;
  one_d.kind = sngnn2d::ModelKind::Score1D;
  sngnn2d::saveModel(sngnn2d::initRandomModel(one_d, 3), score1d);

  const auto engine = sim::loadNavigationEngine(map2d);
  ASSERT_NE(engine, nullptr);
  EXPECT_EQ(engine->header().kind, sngnn2d::ModelKind::Map2D);
  EXPECT_FALSE(engine->header().trained);
  try {
    (void)sim::loadNavigationEngine(score1d);
    FAIL() << "no exception";
  } catch (const sngnn2d::ModelFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(score1d.string()), std::string::npos) << what;
    EXPECT_NE(what.find("1d"), std::string::npos) << what;
  }
  EXPECT_THROW((void)sim::loadNavigationEngine(dir.path() / "missing.model"),
               sngnn2d::ModelFileError);
}

TEST(SimReport, SettingsTextStatesTheSettings) {
  const std::string text = sim::settingsText(sim::NavOptions{});
  for (const char* part :
       {"Settings: robot radius 0.3 m, max speed 0.5 m/s, accel 0.5 m/s^2, max turn rate 1.2 rad/s",
        "simulation step 0.05 s", "replanning at 10 Hz", "timeout 60 s", "goal tolerance 0.3 m",
        "planner grid 0.1 m, walls and objects inflated by 0.4 m",
        "step cost length * (1 + 4 * social cost)",
        "rooms 3 to 10 m a side, L-shaped with probability 0.5", "(0.3 m radius)"}) {
    EXPECT_NE(text.find(part), std::string::npos) << part << "\nin: " << text;
  }
  EXPECT_EQ(text.back(), '\n');
  sim::NavOptions o;
  o.social_weight = 2.5;
  o.control_rate_hz = 5.0;
  sim::WorldOptions w;
  w.room_side_max_m = 7.0;
  const std::string changed = sim::settingsText(o, w);
  EXPECT_NE(changed.find("(1 + 2.5 * social cost)"), std::string::npos) << changed;
  EXPECT_NE(changed.find("replanning at 5 Hz"), std::string::npos) << changed;
  EXPECT_NE(changed.find("rooms 3 to 7 m a side"), std::string::npos) << changed;
}

TEST(SimReport, RerunGivesTheBatchEpisodeWithItsTrajectory) {
  const auto gmm = sim::makeMethod("gmm");
  sim::BatchSpec spec;
  spec.scenario = "B";
  spec.episodes = 2;
  spec.seed = 11;
  const auto batch = sim::runBatch(spec, *gmm, fastOptions());
  sim::World world;
  const sim::EpisodeResult again = sim::rerunWithTrajectory("B", 12, *gmm, fastOptions(), world);
  EXPECT_EQ(world.seed, 12u);
  EXPECT_EQ(again.seed, 12u);
  EXPECT_EQ(again.metrics.d_t, batch[1].metrics.d_t);
  EXPECT_EQ(again.metrics.tau, batch[1].metrics.tau);
  EXPECT_EQ(again.metrics.si_p, batch[1].metrics.si_p);
  EXPECT_EQ(again.straight_line_m, batch[1].straight_line_m);
  EXPECT_FALSE(again.robot_path.empty());  // kept although the options say not to
  EXPECT_EQ(again.human_paths.size(), world.humans.size());
}

TEST(SimReport, RunSummaryWritesWhatItReturns) {
  const TempDir dir("summary");
  const fs::path out = dir.path() / "new" / "folder";  // created by the run
  const auto gmm = sim::makeMethod("gmm");
  sim::SummarySpec spec;
  spec.scenario = "A";
  spec.episodes = 2;
  spec.seed = 7;
  spec.plots = 1;
  spec.command = "sngnn2d navsim --method gmm";
  spec.notes = {"first note", "second note"};
  int batches = 0;
  std::vector<int> done;
  sim::RunProgress progress;
  progress.batch = [&](const std::string& method, const std::string& scenario, int episodes) {
    ++batches;
    EXPECT_EQ(method, "gmm");
    EXPECT_EQ(scenario, "A");
    EXPECT_EQ(episodes, 2);
  };
  progress.episode = [&](const sim::EpisodeResult&, int d, int total) {
    done.push_back(d);
    EXPECT_EQ(total, 2);
  };
  const sim::RunOutput output = sim::runSummary(spec, *gmm, fastOptions(), out, progress);
  EXPECT_EQ(batches, 1);
  EXPECT_EQ(done, (std::vector<int>{1, 2}));
  ASSERT_EQ(output.episodes.size(), 2u);
  EXPECT_EQ(output.episodes[0].seed, 7u);
  EXPECT_EQ(output.episodes[1].seed, 8u);
  EXPECT_EQ(readText(out / "summary.md"), output.markdown);
  EXPECT_TRUE(fs::exists(out / "episodes.json"));
  EXPECT_TRUE(fs::exists(out / "plots" / "seed7.png"));
  EXPECT_FALSE(fs::exists(out / "plots" / "seed8.png"));
  const std::string& md = output.markdown;
  EXPECT_EQ(md.rfind("# navsim: gmm on S_A\n\nCommand: `sngnn2d navsim --method gmm`\n\n", 0), 0u)
      << md;
  const auto first = md.find("first note"), second = md.find("second note");
  const auto table = md.find("| method | scenario |");
  EXPECT_LT(first, second);
  EXPECT_LT(second, table);
  EXPECT_NE(md.find("| gmm | S_A | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Settings: robot radius"), std::string::npos);
  EXPECT_NE(md.find("Episodes 7 to 8 (seed S + k)"), std::string::npos) << md;
  EXPECT_NE(md.find("![seed 7](plots/seed7.png)"), std::string::npos) << md;
}

TEST(SimReport, RunSummaryRefusesBeforeWritingAnything) {
  const TempDir dir("refuse");
  const fs::path out = dir.path() / "out";
  const auto plain = sim::makeMethod("plain");
  sim::SummarySpec spec;
  spec.episodes = 0;
  EXPECT_THROW(sim::runSummary(spec, *plain, fastOptions(), out), sngnn2d::ConfigError);
  spec = {};
  spec.scenario = "D";
  EXPECT_THROW(sim::runSummary(spec, *plain, fastOptions(), out), sngnn2d::ConfigError);
  spec = {};
  spec.plots = -1;
  EXPECT_THROW(sim::runSummary(spec, *plain, fastOptions(), out), sngnn2d::ConfigError);
  spec = {};
  sim::NavOptions bad = fastOptions();
  bad.control_rate_hz = 50.0;
  EXPECT_THROW(sim::runSummary(spec, *plain, bad, out), sngnn2d::ConfigError);
  EXPECT_FALSE(fs::exists(out));
}

TEST(SimReport, UnwritableOutputIsAFileError) {
  const TempDir dir("unwritable");
  const fs::path file = dir.path() / "a_file";
  std::ofstream(file) << "x";
  sim::SummarySpec spec;
  spec.episodes = 1;
  spec.plots = 0;
  EXPECT_THROW(sim::runSummary(spec, *sim::makeMethod("plain"), fastOptions(), file / "out"),
               sngnn2d::FileError);
  sim::ReportSpec report;
  report.episodes = 1;
  EXPECT_THROW(sim::runReport(report, {}, fastOptions(), file / "out"), sngnn2d::FileError);
}

TEST(SimReport, RunReportRunsEveryMethodOnTheSameEpisodes) {
  const TempDir dir("report");
  const auto plain = sim::makeMethod("plain");
  const auto gmm = sim::makeMethod("gmm");
  sim::ReportSpec spec;
  spec.scenarios = {"A", "C"};
  spec.episodes = 1;
  spec.seed = 1;
  spec.plots = 1;
  spec.command = "sngnn2d navsim-report";
  spec.notes = {"a note"};
  std::vector<std::string> batches;
  sim::RunProgress progress;
  progress.batch = [&](const std::string& method, const std::string& scenario, int) {
    batches.push_back(method + " " + scenario);
  };
  const sim::RunOutput output =
      sim::runReport(spec, {plain.get(), gmm.get()}, fastOptions(), dir.path(), progress);
  EXPECT_EQ(batches, (std::vector<std::string>{"plain A", "plain C", "gmm A", "gmm C"}));
  ASSERT_EQ(output.episodes.size(), 4u);  // 2 methods x 2 scenario types x 1 episode
  EXPECT_EQ(output.episodes[0].method, "plain");
  EXPECT_EQ(output.episodes[1].scenario, "C");
  EXPECT_EQ(output.episodes[2].method, "gmm");
  EXPECT_EQ(output.episodes[0].straight_line_m, output.episodes[2].straight_line_m);
  EXPECT_EQ(readText(dir.path() / "report.md"), output.markdown);
  const std::string& md = output.markdown;
  EXPECT_EQ(
      md.rfind("# Navigation evaluation\n\nCommand: `sngnn2d navsim-report`\n\na note\n\n", 0), 0u)
      << md;
  EXPECT_LT(md.find("## plain"), md.find("## gmm"));
  EXPECT_NE(md.find("## Paired comparisons"), std::string::npos);
  EXPECT_NE(md.find("Paired: gmm minus plain"), std::string::npos);
  EXPECT_EQ(md.find("Paired: sngnn2d"), std::string::npos);  // not run
  EXPECT_NE(md.find("![S_C seed 1](plots/SC_seed1.png)"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir.path() / "plots" / "SA_seed1.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "plots" / "SC_seed1.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "episodes.json"));
}

TEST(SimReport, RunReportWithoutMethodsAndWithBadInput) {
  const TempDir dir("empty");
  sim::ReportSpec spec;
  spec.episodes = 1;
  spec.notes = {"sngnn2d was skipped"};
  const sim::RunOutput output = sim::runReport(spec, {}, fastOptions(), dir.path());
  EXPECT_TRUE(output.episodes.empty());
  EXPECT_NE(output.markdown.find("sngnn2d was skipped"), std::string::npos);
  EXPECT_EQ(output.markdown.find("## "), std::string::npos);  // no table, no pairs, no plots
  const auto plain = sim::makeMethod("plain");
  EXPECT_THROW(sim::runReport(spec, {plain.get(), nullptr}, fastOptions(), dir.path() / "x"),
               sngnn2d::ConfigError);
  spec.scenarios = {"A", "Z"};
  EXPECT_THROW(sim::runReport(spec, {plain.get()}, fastOptions(), dir.path() / "x"),
               sngnn2d::ConfigError);
  EXPECT_FALSE(fs::exists(dir.path() / "x"));
}

TEST(SimBatch, ProgressOncePerEpisodeFromTwoThreads) {
  sim::BatchSpec spec;
  spec.scenario = "A";
  spec.episodes = 5;
  spec.seed = 20;
  spec.jobs = 2;
  std::set<std::uint64_t> seeds;
  std::atomic<int> inside{0};
  bool overlapped = false;
  const auto results = sim::runBatch(spec, *sim::makeMethod("plain"), fastOptions(),
                                     [&](const sim::EpisodeResult& r) {
                                       if (inside.fetch_add(1) != 0) overlapped = true;
                                       seeds.insert(r.seed);
                                       inside.fetch_sub(1);
                                     });
  EXPECT_FALSE(overlapped);
  EXPECT_EQ(seeds, (std::set<std::uint64_t>{20, 21, 22, 23, 24}));
  ASSERT_EQ(results.size(), 5u);
  for (std::size_t k = 0; k < results.size(); ++k) EXPECT_EQ(results[k].seed, 20 + k);
}

TEST(SimBatch, AnEpisodesExceptionReachesTheCaller) {
  const FailingMethod failing;
  for (int jobs : {1, 2}) {
    sim::BatchSpec spec;
    spec.episodes = 3;
    spec.jobs = jobs;
    EXPECT_THROW(sim::runBatch(spec, failing, fastOptions()), std::runtime_error) << jobs;
  }
  sim::BatchSpec spec;
  spec.jobs = 0;
  EXPECT_THROW(sim::runBatch(spec, failing, fastOptions()), sngnn2d::ConfigError);
}

TEST(SimReport, WalkerMetricsInJsonTablesAndPairs) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  sim::EpisodeResult a;
  a.seed = 1;
  a.scenario = "headon";
  a.method = "gmm-vel";
  a.reached = true;
  a.metrics.si_i_walking = 2.0;
  a.metrics.si_p_walking = 10.0;
  a.metrics.si_p_standing = kNaN;  // nobody standing
  a.metrics.ttc_min = kInf;        // never on a collision course
  a.metrics.ttc_lt1 = 0.0;
  a.metrics.ttc_lt2 = 0.0;
  sim::EpisodeResult b = a;
  b.method = "gmm";
  b.metrics.si_p_walking = 30.0;
  b.metrics.ttc_min = 0.8;
  b.metrics.ttc_lt1 = 4.0;
  b.metrics.ttc_lt2 = 9.0;

  const TempDir dir("walker_json");
  sim::writeEpisodesJson({a, b}, dir.path() / "episodes.json");
  const std::string json = readText(dir.path() / "episodes.json");
  EXPECT_NE(json.find("\"si_p_standing\": null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ttc_min\": null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ttc_min\": 0.8"), std::string::npos) << json;
  EXPECT_LT(json.find("\"plan_ms\""), json.find("\"si_i_walking\""));  // after the old keys
  EXPECT_LT(json.find("\"si_i_walking\""), json.find("\"ttc_lt2\""));

  const sim::BatchSummary sa = sim::summarize({a});
  EXPECT_EQ(sa.si_p_walking.n, 1);
  EXPECT_EQ(sa.si_p_walking.mean, 10.0);
  EXPECT_EQ(sa.si_p_standing.n, 0);  // the empty group is left out
  EXPECT_EQ(sa.ttc_min.n, 0);        // so is +infinity
  EXPECT_EQ(sa.ttc_lt1.n, 1);
  const std::string table = sim::markdownTable({sa, sim::summarize({b})});
  EXPECT_NE(table.find("si_p walking (%) | si_p standing (%) | TTC min (s)"), std::string::npos);
  EXPECT_NE(table.find("| 2.0 (0.0) | 10.0 (0.0) | - | - | 0.0 (0.0) | 0.0 (0.0) |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| 0.80 (0.00) | 4.0 (0.0) | 9.0 (0.0) |"), std::string::npos) << table;

  const std::string pairs = sim::pairedComparison({a}, {b});
  EXPECT_NE(pairs.find("si_p walking (%) | si_p standing (%) | TTC < 1 s (%) |"), std::string::npos)
      << pairs;
  // si_p_walking 10 - 30, si_p_standing not defined, ttc_lt1 0 - 4.
  EXPECT_NE(pairs.find("| -20.0 [-20.0, -20.0]; 1 / 0 | - | -4.0 [-4.0, -4.0]; 1 / 0 |"),
            std::string::npos)
      << pairs;
}

TEST(SimReport, BootstrapIntervalOfAConstantIsThatConstant) {
  const sim::BootstrapInterval ci = sim::bootstrapMean(std::vector<double>(50, 1.0), 2000);
  EXPECT_EQ(ci.n, 50);
  EXPECT_EQ(ci.mean, 1.0);
  EXPECT_EQ(ci.lo, 1.0);
  EXPECT_EQ(ci.hi, 1.0);
  const sim::BootstrapInterval none = sim::bootstrapMean({});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean) && std::isnan(none.lo) && std::isnan(none.hi));
}

TEST(SimReport, BootstrapIntervalOfSymmetricNoiseContainsZero) {
  // +-1 alternating (mean exactly 0) and a deterministic symmetric spread.
  std::vector<double> v;
  for (int k = 0; k < 40; ++k) v.push_back(k % 2 == 0 ? 1.0 : -1.0);
  for (int k = 1; k <= 10; ++k) {
    v.push_back(0.3 * k);
    v.push_back(-0.3 * k);
  }
  const sim::BootstrapInterval ci = sim::bootstrapMean(v, 2000, 0.95, 7);
  EXPECT_NEAR(ci.mean, 0.0, 1e-12);
  EXPECT_LT(ci.lo, 0.0);
  EXPECT_GT(ci.hi, 0.0);
  // About 1.96 standard errors each side: sd of v is about 1.2, n = 60, so about 0.3.
  EXPECT_GT(ci.hi - ci.lo, 0.3);
  EXPECT_LT(ci.hi - ci.lo, 1.0);
  // A clear shift is outside zero.
  std::vector<double> shifted = v;
  for (double& x : shifted) x += 2.0;
  const sim::BootstrapInterval up = sim::bootstrapMean(shifted, 2000, 0.95, 7);
  EXPECT_GT(up.lo, 0.0);
  EXPECT_NEAR(up.hi - up.lo, ci.hi - ci.lo, 1e-9);  // same seed, same resamples
}

TEST(SimReport, BootstrapIsDeterministicForASeedAndChecksItsOptions) {
  std::vector<double> v;
  for (int k = 0; k < 30; ++k) v.push_back(std::sin(1.7 * k) + 0.1 * k);
  const sim::BootstrapInterval a = sim::bootstrapMean(v, 500, 0.95, 3);
  const sim::BootstrapInterval b = sim::bootstrapMean(v, 500, 0.95, 3);
  const sim::BootstrapInterval c = sim::bootstrapMean(v, 500, 0.95, 4);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_TRUE(a.lo != c.lo || a.hi != c.hi);
  EXPECT_LE(a.lo, a.mean);
  EXPECT_GE(a.hi, a.mean);
  const sim::BootstrapInterval narrow = sim::bootstrapMean(v, 500, 0.5, 3);
  EXPECT_GE(narrow.lo, a.lo);
  EXPECT_LE(narrow.hi, a.hi);
  EXPECT_THROW((void)sim::bootstrapMean(v, 0), sngnn2d::ConfigError);
  EXPECT_THROW((void)sim::bootstrapMean(v, 100, 1.0), sngnn2d::ConfigError);
  EXPECT_THROW((void)sim::bootstrapMean({1.0, std::nan("")}), sngnn2d::ConfigError);
}

TEST(SimReport, PairedComparisonShowsTheIntervalOfAConstantDifference) {
  std::vector<sim::EpisodeResult> a, b;
  const std::string scenario = "A", name_a = "x", name_b = "y";
  for (int k = 0; k < 5; ++k) {
    sim::EpisodeResult r;
    r.seed = static_cast<std::uint64_t>(k);
    r.scenario = scenario;
    r.method = name_a;
    r.reached = true;
    r.metrics.tau = 10.0 + k;
    r.metrics.si_p_walking = std::numeric_limits<double>::quiet_NaN();
    r.metrics.si_p_standing = std::numeric_limits<double>::quiet_NaN();
    a.push_back(r);
    sim::EpisodeResult rb = r;
    rb.method = name_b;
    rb.metrics.tau = 9.0 + k;  // a - b = 1 in every pair
    b.push_back(std::move(rb));
  }
  const std::string md = sim::pairedComparison(a, b);
  EXPECT_NE(md.find("| S_A | 5 | +1.00 [1.00, 1.00]; 0 / 5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("95 % bootstrap interval"), std::string::npos) << md;
}

TEST(SimReport, MeanGapToCurve) {
  const std::vector<std::pair<double, double>> gmm{{5.0, 60.0}, {4.0, 70.0}, {6.0, 50.0}};
  int used = -1;
  // On the curve at 4.5 (65), 3 above it at 5.5 (55 + 3), one point outside the range.
  EXPECT_NEAR(sim::meanGapToCurve(gmm, {{4.5, 65.0}, {5.5, 58.0}, {7.0, 0.0}}, &used), 1.5, 1e-12);
  EXPECT_EQ(used, 2);
  EXPECT_TRUE(std::isnan(sim::meanGapToCurve(gmm, {{3.0, 1.0}}, &used)));
  EXPECT_EQ(used, 0);
  EXPECT_TRUE(std::isnan(sim::meanGapToCurve({{5.0, 1.0}}, {{5.0, 1.0}})));
}

TEST(SimReport, SweepWritesTablesParetoViewAndSweepJson) {
  const TempDir dir("sweep");
  const auto gmm = sim::makeMethod("gmm");
  const auto plain = sim::makeMethod("plain");
  sim::ReportSpec spec;
  spec.scenarios = {"A"};
  spec.episodes = 1;
  spec.plots = 0;
  spec.sweep.scenario = "A";
  spec.sweep.weights = {0.0, 4.0};
  const sim::RunOutput output =
      sim::runReport(spec, {gmm.get(), plain.get()}, fastOptions(), dir.path());
  EXPECT_EQ(output.episodes.size(), 2u);  // the report's own, not the sweep's
  const std::string& md = output.markdown;
  EXPECT_NE(md.find("## Social-weight sweep on S_A"), std::string::npos) << md;
  EXPECT_NE(md.find("### gmm, linear"), std::string::npos) << md;
  EXPECT_NE(md.find("### plain, linear"), std::string::npos) << md;
  EXPECT_NE(
      md.find("| w | reached | success | d_t (m) | tau (s) | si_i (%) | si_p (%) | si_r (%) |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0 | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 4 | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("![sweep S_A linear](sweep_A.png)"), std::string::npos) << md;
  EXPECT_NE(md.find("- plain (linear): "), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir.path() / "sweep_A.png"));
  const std::string json = readText(dir.path() / "sweep.json");
  EXPECT_NE(json.find("\"social_weight\": 4.0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"cost_mapping\": \"linear\""), std::string::npos);
  std::size_t objects = 0;
  for (std::size_t p = json.find("\"seed\""); p != std::string::npos;
       p = json.find("\"seed\"", p + 1)) {
    ++objects;
  }
  EXPECT_EQ(objects, 4u);  // 2 methods x 2 weights x 1 episode
  // Without weights there is no sweep.
  const TempDir none("nosweep");
  spec.sweep.weights.clear();
  const std::string plain_md =
      sim::runReport(spec, {gmm.get()}, fastOptions(), none.path()).markdown;
  EXPECT_EQ(plain_md.find("sweep"), std::string::npos);
  EXPECT_FALSE(fs::exists(none.path() / "sweep.json"));
  // Bad sweeps are refused before anything runs.
  spec.sweep.weights = {-1.0};
  EXPECT_THROW((void)sim::runReport(spec, {gmm.get()}, fastOptions(), none.path() / "x"),
               sngnn2d::ConfigError);
  EXPECT_FALSE(fs::exists(none.path() / "x"));
  spec.sweep.weights = {1.0};
  spec.sweep.scenario = "Z";
  EXPECT_THROW((void)sim::runReport(spec, {gmm.get()}, fastOptions(), none.path() / "x"),
               sngnn2d::ConfigError);
}

TEST(SimReport, SettingsTextNamesANonLinearMapping) {
  sim::NavOptions o;
  EXPECT_EQ(sim::settingsText(o).find("mapped"), std::string::npos);
  o.cost_mapping = sim::StepCostMapping::parse("power:2");
  EXPECT_NE(sim::settingsText(o).find("with the social cost mapped by power:2"), std::string::npos);
}
