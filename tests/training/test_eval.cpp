// Tests of training/eval.hpp: datasets read from SocNav1 files and bootstrap folders, and the
// figures the trainers and `sngnn2d eval` report, on generated scenes and tiny models. The
// figures are checked against hand computations with models whose output is known exactly
// (every weight and bias zero: the final sigmoid gives 0.5 everywhere).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/eval.hpp"
#include "sngnn2d/training/generator.hpp"

namespace sngnn2d::training {
namespace {

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("sngnn2d_eval_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

Model tiny1d(std::uint64_t seed = 5) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  arch.hidden_widths = {6, 6};
  return initRandomModel(arch, seed);
}

Model tiny2d(std::uint64_t seed = 5) {
  ArchitectureOptions arch;
  arch.hidden_widths = {6, 6};
  arch.gnn_out_channels = 4;
  arch.deconv1_channels = 4;
  return initRandomModel(arch, seed);
}

// Every weight and bias zero: a 1d model scores 0.5 and a 2d model's map is 0.5 everywhere.
Model zeroed(Model m) {
  for (auto& [name, tensor] : m.tensors) std::fill(tensor.data.begin(), tensor.data.end(), 0.0f);
  return m;
}

// Generated scenes with a score each, as SocNav1 JSON lines.
std::vector<Scene> ratedScenes(std::size_t count) {
  std::vector<Scene> scenes = generateScenes(31, 0, count);
  for (std::size_t i = 0; i < count; ++i) scenes[i].score = 10.0 * static_cast<double>(i % 10);
  return scenes;
}

// ---- Datasets from files --------------------------------------------------------------------

TEST(SocNav1Dataset, TargetsAreScoreOver100AndBadLinesAreCounted) {
  TempDir dir("socnav");
  const std::vector<Scene> rated = ratedScenes(6);
  const auto file = dir.path() / "rated.jsonl";
  writeSocNav1File(file, rated);
  {  // three lines that cannot be used: not JSON, no score, a scene that fails validation
    std::ofstream out(file, std::ios::app);
    out << "{not json\n";
    out << toSocNav1(generateScene(31, 100)) << "\n";
    Scene bad = rated[0];
    bad.interactions.push_back({1, 999});  // a link to no entity
    out << toSocNav1(bad) << "\n";
  }
  const SocNav1Dataset d = socnavDataset(file);
  EXPECT_EQ(d.skipped, 3u);
  ASSERT_EQ(d.skipped_lines.size(), 3u);
  EXPECT_EQ(d.skipped_lines[0].rfind(file.string() + ":7: ", 0), 0u) << d.skipped_lines[0];
  EXPECT_EQ(d.skipped_lines[1], file.string() + ":8: no score");
  EXPECT_EQ(d.skipped_lines[2].rfind(file.string() + ":9: ", 0), 0u) << d.skipped_lines[2];
  ASSERT_EQ(d.data.size(), 6u);
  EXPECT_FALSE(d.data.isMap());
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(d.data.scores[i], static_cast<float>(rated[i].score.value() / 100.0));
    EXPECT_EQ(d.data.scenes[i].humans.size(), rated[i].humans.size());
  }

  const SocNav1Dataset mirrored = socnavDataset(file, true, 4);
  ASSERT_EQ(mirrored.data.size(), 8u);  // the first 4 scenes, each followed by its mirror
  for (std::size_t i = 0; i < 4; ++i) {
    const Scene& s = mirrored.data.scenes[2 * i];
    const Scene& m = mirrored.data.scenes[2 * i + 1];
    EXPECT_EQ(mirrored.data.scores[2 * i], mirrored.data.scores[2 * i + 1]);
    EXPECT_EQ(mirrored.data.scores[2 * i], d.data.scores[i]);
    ASSERT_EQ(s.humans.size(), m.humans.size());
    for (std::size_t h = 0; h < s.humans.size(); ++h) {
      EXPECT_NEAR(m.humans[h].y, -s.humans[h].y, 1e-9);
      EXPECT_NEAR(m.humans[h].x, s.humans[h].x, 1e-9);
    }
  }
  EXPECT_THROW(socnavDataset(dir.path() / "missing.jsonl"), std::runtime_error);
}

TEST(BootstrapDataset, HoldsTheShardsMapsInOrderAndHonoursTheLimit) {
  TempDir dir("bootstrap");
  writeSceneFile(dir.path() / "scenes.jsonl", 8, 0, 5);
  BootstrapJob job;
  job.model = tiny1d();
  job.scenes_file = dir.path() / "scenes.jsonl";
  job.out_dir = dir.path() / "bs";
  job.shard_size = 2;
  job.threads = 2;
  runBootstrap(job);
  const std::vector<BootstrapSample> samples = readBootstrapSet(job.out_dir);
  ASSERT_EQ(samples.size(), 5u);

  const Dataset d = bootstrapDataset(job.out_dir);
  ASSERT_EQ(d.size(), 5u);
  ASSERT_TRUE(d.isMap());
  ASSERT_EQ(d.maps.size(), 5u * kMapCells);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(d.scenes[i].identifier, samples[i].scene.identifier);
    EXPECT_TRUE(std::equal(samples[i].map.data(), samples[i].map.data() + kMapCells,
                           d.maps.data() + i * kMapCells))
        << "map " << i;
  }
  EXPECT_EQ(bootstrapDataset(job.out_dir, 3).size(), 3u);
  EXPECT_THROW(bootstrapDataset(dir.path() / "nothing"), BootstrapError);
}

// ---- The figures ----------------------------------------------------------------------------

TEST(Evaluate, ScoreMseMatchesAHandComputation) {
  const Engine engine(zeroed(tiny1d()));
  Dataset d;
  d.scenes = generateScenes(4, 0, 4);
  d.scores = {0.1f, 0.4f, 0.5f, 0.9f};
  for (const Scene& s : d.scenes) ASSERT_NEAR(engine.score(s), 0.5, 1e-6);
  // Errors 0.4, 0.1, 0, -0.4: (0.16 + 0.01 + 0 + 0.16) / 4.
  const EvalResult r = evaluate(engine, d);
  EXPECT_EQ(r.metric, EvalMetric::ScoreMse);
  EXPECT_EQ(r.n, 4u);
  EXPECT_NEAR(r.mse, 0.0825, 1e-6);
  EXPECT_GT(r.seconds_per_scene, 0.0);
  EXPECT_EQ(engineMse(engine, d), r.mse);
  EXPECT_EQ(toString(r.metric), "score_mse_vs_human_score");
}

TEST(Evaluate, MapMseAndCentrePixelMatchAHandComputation) {
  const Engine engine(zeroed(tiny2d()));
  Dataset d;
  d.scenes = generateScenes(4, 0, 2);
  d.maps.assign(2 * kMapCells, 0.5f);  // map 0: exact except its centre cell, 1.0
  d.maps[kCentreCell * kMapSize + kCentreCell] = 1.0f;
  std::fill(d.maps.begin() + kMapCells, d.maps.end(), 0.0f);  // map 1: 0 everywhere
  const EvalResult r = evaluate(engine, d);
  EXPECT_EQ(r.metric, EvalMetric::MapMse);
  EXPECT_EQ(r.n, 2u);
  // Map 0: one cell off by 0.5 (0.25 / 5329); map 1: every cell off by 0.5 (0.25).
  EXPECT_NEAR(r.mse, (0.25 / kMapCells + 0.25) / 2.0, 1e-6);
  EXPECT_NEAR(r.centre_pixel_mse, 0.25, 1e-6);
  EXPECT_EQ(toString(r.metric), "map_mse");

  // The same 2d model on scores: its centre pixel against them.
  Dataset rated;
  rated.scenes = d.scenes;
  rated.scores = {0.1f, 0.9f};
  const EvalResult c = evaluate(engine, rated);
  EXPECT_EQ(c.metric, EvalMetric::CentrePixelMse);
  EXPECT_NEAR(c.mse, 0.16, 1e-6);
  EXPECT_EQ(toString(c.metric), "centre_pixel_mse_vs_human_score");
}

TEST(Evaluate, OnARandomModelEachSceneCountsEqually) {
  // The figure is the plain mean of the per-scene errors of the engine's own outputs.
  const Engine engine(tiny2d(9));
  Dataset d;
  d.scenes = generateScenes(12, 0, 3);
  d.maps.assign(3 * kMapCells, 0.0f);
  for (std::size_t i = 0; i < d.maps.size(); ++i) d.maps[i] = static_cast<float>(i % 7) / 7.0f;
  double expected = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const MapF map = engine.infer(d.scenes[i]);
    double sum = 0.0;
    for (int c = 0; c < kMapCells; ++c) {
      const double e = static_cast<double>(map.data()[c]) - d.maps[i * kMapCells + c];
      sum += e * e;
    }
    expected += sum / kMapCells / 3.0;
  }
  EXPECT_NEAR(evaluate(engine, d).mse, expected, 1e-6 * expected);
}

TEST(Evaluate, RejectsDataThatDoNotFitAndGivesZerosWhenEmpty) {
  const Engine one_d(tiny1d());
  Dataset maps;
  maps.scenes = generateScenes(4, 0, 1);
  maps.maps.assign(kMapCells, 0.5f);
  EXPECT_THROW(evaluate(one_d, maps), ConfigError);  // map targets need a 2d model
  Dataset short_scores;
  short_scores.scenes = generateScenes(4, 0, 2);
  short_scores.scores = {0.5f};
  EXPECT_THROW(evaluate(one_d, short_scores), ConfigError);
  const EvalResult empty = evaluate(one_d, Dataset{});
  EXPECT_EQ(empty.n, 0u);
  EXPECT_EQ(empty.mse, 0.0);
}

TEST(Evaluate, AgreesWithTheFileLoaders) {
  // What `sngnn2d eval` does: a SocNav1 file through socnavDataset, then evaluate().
  TempDir dir("files");
  const std::vector<Scene> rated = ratedScenes(5);
  writeSocNav1File(dir.path() / "rated.jsonl", rated);
  const Engine engine(tiny1d(3));
  double sum = 0.0;
  for (const Scene& s : rated) {
    const double e = static_cast<double>(engine.score(s)) -
                     static_cast<double>(static_cast<float>(*s.score / 100.0));
    sum += e * e;
  }
  const EvalResult r = evaluate(engine, socnavDataset(dir.path() / "rated.jsonl").data);
  EXPECT_EQ(r.n, 5u);
  EXPECT_NEAR(r.mse, sum / 5.0, 1e-12);
}

}  // namespace
}  // namespace sngnn2d::training
