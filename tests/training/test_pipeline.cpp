// A tiny end-to-end run of the training pipeline on real SocNav1 data: SNGNN-1D on a few hundred
// rated scenes, a bootstrapped set of generated scenes sampled from it, SNGNN-2D on that set.
// Each training must lower its dev loss by a stated factor and leave a model file that loads in
// the engine. Skips with a message when SocNav1 is absent.
// Then the trainers' recipe (TrainJob, runTraining: what `sngnn2d train-1d`/`train-2d` run) on
// generated data, which needs nothing but the library.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/eval.hpp"
#include "sngnn2d/training/fit.hpp"
#include "sngnn2d/training/generator.hpp"

namespace sngnn2d::training {
namespace {

std::filesystem::path socnavDir() {
  if (const char* env = std::getenv("SNGNN2D_SOCNAV1_DIR")) return env;
  return SNGNN2D_SOCNAV1_DIR;
}

Dataset rated(const std::filesystem::path& file, std::size_t count) {
  Dataset d;
  for (const auto& rec : readSocNav1File(file)) {
    if (d.size() >= count) break;
    if (!rec.scene || !rec.scene->score) continue;
    d.scenes.push_back(*rec.scene);
    d.scores.push_back(static_cast<float>(*rec.scene->score / 100.0));
  }
  return d;
}

TEST(TrainingPipeline, TinyEndToEndRunLowersDevLossAndShipsLoadableModels) {
  const auto dir = socnavDir();
  if (!std::filesystem::exists(dir / "train.jsonl")) {
    GTEST_SKIP() << "SocNav1 not found at " << dir << "; fetch it with scripts/fetch-socnav1.sh";
  }
  const auto work =
      std::filesystem::temp_directory_path() / ("sngnn2d_pipeline_" + std::to_string(::getpid()));
  std::filesystem::remove_all(work);

  // 1. SNGNN-1D on 1000 rated scenes, judged on 150 dev scenes.
  const Dataset train1 = rated(dir / "train.jsonl", 1000);
  const Dataset dev1 = rated(dir / "dev.jsonl", 150);
  ArchitectureOptions a1;
  a1.kind = ModelKind::Score1D;
  a1.hidden_widths = {16, 16, 16};
  TrainerOptions o1;
  o1.threads = 2;
  o1.seed = 3;
  o1.schedule.base_lr = 3e-3;
  Trainer t1(initRandomModel(a1, 3), o1);
  const GraphBuilder b1 = GraphBuilder(graphGeometryOf(t1.model().header));
  const double before1 = evaluateDataset(t1, b1, dev1);
  FitOptions f1;
  f1.epochs = 25;  // about 1500 steps: a run of this size needs them to beat the mean score
  f1.batch_size = 16;
  f1.out_dir = work / "1d";
  const FitResult r1 = fit(t1, b1, train1, dev1, f1);
  // Stated factor: the random model's dev MSE (about 0.13, sigmoid outputs near 0.5) must at
  // least halve; predicting the training scenes' mean score gets 0.125 on these 150 scenes, so
  // passing needs a model that reads the scene.
  EXPECT_LT(r1.best_dev_loss, 0.5 * before1) << "before " << before1;
  const Model m1 = loadModel(work / "1d" / "best.model");
  EXPECT_TRUE(m1.header.trained);

  // 2. Bootstrap 48 generated scenes from it.
  MapSampler sampler(m1);
  Dataset train2, dev2;
  for (std::uint64_t k = 0; k < 48; ++k) {
    Dataset& d = k < 36 ? train2 : dev2;
    d.scenes.push_back(generateScene(11, k));
    const MapF map = sampler.sample(d.scenes.back());
    d.maps.insert(d.maps.end(), map.data(), map.data() + kMapCells);
  }

  // 3. SNGNN-2D on 36 maps, judged on 12.
  ArchitectureOptions a2;
  a2.hidden_widths = {10, 10, 10};
  a2.gnn_out_channels = 6;
  a2.deconv1_channels = 6;
  TrainerOptions o2;
  o2.threads = 2;
  o2.seed = 4;
  o2.schedule.base_lr = 3e-3;
  Trainer t2(initRandomModel(a2, 4), o2);
  const GraphBuilder b2 = GraphBuilder(graphGeometryOf(t2.model().header));
  const double before2 = evaluateDataset(t2, b2, dev2);
  FitOptions f2;
  f2.epochs = 6;
  f2.batch_size = 4;
  f2.out_dir = work / "2d";
  const FitResult r2 = fit(t2, b2, train2, dev2, f2);
  // Stated factor: a third of the random model's map MSE.
  EXPECT_LT(r2.best_dev_loss, before2 / 3.0) << "before " << before2;
  const Engine engine(loadModel(work / "2d" / "best.model"));
  const MapF map = engine.infer(dev2.scenes[0]);
  EXPECT_EQ(map.rows(), kMapSize);
  std::filesystem::remove_all(work);
}

// ---- The trainers' recipe on generated data --------------------------------------------------

class TrainRecipe : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("sngnn2d_recipe_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Generated scenes rated by how many humans they hold (a learnable score).
  std::filesystem::path ratedFile(const std::string& name, std::uint64_t first, std::size_t n) {
    std::vector<Scene> scenes = generateScenes(13, first, n);
    for (Scene& s : scenes) s.score = 100.0 / (1.0 + static_cast<double>(s.humans.size()));
    const auto path = dir_ / name;
    writeSocNav1File(path, scenes);
    return path;
  }

  // Bootstrap folders dir_/train and dir_/dev of `count` generated scenes each (generator seed
  // `seed`, dev from scene 50 on), sampled from a small random SNGNN-1D, which is returned.
  Model bootstrapTrainAndDev(std::uint64_t seed, std::size_t count,
                             const GeneratorOptions& generator = {}) const {
    BootstrapJob bs;
    ArchitectureOptions a1;
    a1.kind = ModelKind::Score1D;
    a1.hidden_widths = {6, 6};
    bs.model = initRandomModel(a1, 2);
    bs.shard_size = 4;
    bs.threads = 2;
    for (const char* split : {"train", "dev"}) {
      bs.scenes_file = dir_ / (std::string(split) + ".jsonl");
      writeSceneFile(bs.scenes_file, seed, split[0] == 't' ? 0 : 50, count, generator);
      bs.out_dir = dir_ / split;
      runBootstrap(bs);
    }
    return bs.model;
  }

  TrainJob tinyJob(ModelKind kind) const {
    TrainJob job;
    job.kind = kind;
    job.out_dir = dir_ / "run";
    job.arch.hidden_widths = {6, 6};
    job.arch.gnn_out_channels = 4;
    job.arch.deconv1_channels = 4;
    job.epochs = 2;
    job.batch = 4;
    job.threads = 2;
    job.lr = 3e-3;
    return job;
  }

  std::filesystem::path dir_;
};

TEST_F(TrainRecipe, OneDRunReportsTheEnginesFiguresOnBestModelAndResumes) {
  TrainJob job = tinyJob(ModelKind::Score1D);
  job.train = ratedFile("train.jsonl", 0, 12);
  job.dev = ratedFile("dev.jsonl", 100, 6);
  const TrainData data = loadTrainData(job);
  EXPECT_EQ(data.train.size(), 24u);  // mirrored
  EXPECT_EQ(data.dev.size(), 6u);
  EXPECT_TRUE(data.skipped_lines.empty());
  const Model init = initialModel(job);
  EXPECT_EQ(init.header.kind, ModelKind::Score1D);
  EXPECT_EQ(init.header.name, "sngnn1d");
  EXPECT_EQ(init.header.version, "train-1d-seed-1");
  EXPECT_EQ(init.header.metadata.at("trained_on"), job.train.string());

  const TrainSummary s = runTraining(job, data, init);
  EXPECT_EQ(s.fit.epochs_run, 2);
  EXPECT_EQ(s.model, job.out_dir / "best.model");
  const Engine engine(loadModel(s.model));
  EXPECT_TRUE(engine.header().trained);
  EXPECT_EQ(s.dev_mse, engineMse(engine, data.dev));
  // The training figure is on the scenes as rated, not their mirrored copies.
  EXPECT_EQ(s.train_mse, engineMse(engine, socnavDataset(job.train).data));
  EXPECT_TRUE(std::filesystem::exists(job.out_dir / "last.ckpt"));
  EXPECT_TRUE(std::filesystem::exists(job.out_dir / "log.jsonl"));

  // Run again: the checkpoint says the run is finished, so nothing changes.
  const TrainSummary again = runTraining(job, data, initialModel(job));
  EXPECT_EQ(again.fit.epochs_run, 2);
  EXPECT_EQ(again.dev_mse, s.dev_mse);
  EXPECT_EQ(again.train_mse, s.train_mse);
}

TEST_F(TrainRecipe, TwoDRunOnABootstrappedSetAndWhatIsRefused) {
  const Model model_1d = bootstrapTrainAndDev(17, 6);
  TrainJob job = tinyJob(ModelKind::Map2D);
  job.train = dir_ / "train";
  job.dev = dir_ / "dev";
  job.epochs = 1;
  job.limit = 5;
  const TrainData data = loadTrainData(job);
  EXPECT_EQ(data.train.size(), 5u);
  EXPECT_EQ(data.dev.size(), 6u);
  const TrainSummary s = runTraining(job, data, initialModel(job));
  const Engine engine(loadModel(s.model));
  EXPECT_EQ(engine.header().kind, ModelKind::Map2D);
  EXPECT_EQ(s.train_mse, engineMse(engine, data.train));
  EXPECT_EQ(s.dev_mse, engineMse(engine, data.dev));

  // A 1d model to start a 2d run from, options out of range, data of the other kind.
  saveModel(model_1d, dir_ / "one_d.model");
  TrainJob bad = job;
  bad.init = dir_ / "one_d.model";
  EXPECT_THROW(initialModel(bad), ConfigError);
  bad.init = dir_ / "missing.model";
  EXPECT_THROW(initialModel(bad), ModelFileError);
  bad = job;
  bad.epochs = 0;
  EXPECT_THROW(loadTrainData(bad), ConfigError);
  bad = job;
  bad.lr = -1.0;
  EXPECT_THROW(bad.validate(), ConfigError);
  bad = job;
  bad.kind = ModelKind::Score1D;  // a bootstrap folder is not a SocNav1 file
  EXPECT_THROW(loadTrainData(bad), std::runtime_error);
}

// The student's recipe (issue 14): a dynamic-schema run on a set of moving people, each sample
// followed by its mirror (velocities and map too), started from a static model widened with zero
// weights for the velocity inputs.
TEST_F(TrainRecipe, TwoDDynamicRunMirrorsSamplesAndWidensAStaticInit) {
  GeneratorOptions motion;
  motion.motion.enabled = true;
  motion.motion.standing_fraction = 0.0;
  bootstrapTrainAndDev(19, 5, motion);
  TrainJob job = tinyJob(ModelKind::Map2D);
  job.train = dir_ / "train";
  job.dev = dir_ / "dev";
  job.epochs = 1;
  job.mirror_maps = true;
  job.schema = GraphSchema::Dynamic;
  const TrainData data = loadTrainData(job);
  const Dataset plain = bootstrapDataset(job.train);
  ASSERT_EQ(data.train.size(), 2 * plain.size());
  EXPECT_EQ(data.dev.size(), 5u);  // the dev set is never mirrored
  bool some_vy = false;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    const Scene& s = data.train.scenes[2 * i];
    const Scene& m = data.train.scenes[2 * i + 1];
    ASSERT_EQ(s.humans.size(), m.humans.size());
    for (std::size_t k = 0; k < s.humans.size(); ++k) {
      EXPECT_EQ(m.humans[k].y, -s.humans[k].y);
      EXPECT_EQ(m.humans[k].vx, s.humans[k].vx);
      EXPECT_EQ(m.humans[k].vy, -s.humans[k].vy);
      some_vy = some_vy || s.humans[k].vy != 0.0;
    }
    const float* map = data.train.maps.data() + 2 * i * kMapCells;
    const float* mirrored = map + kMapCells;
    for (int r = 0; r < kMapSize; r += 9) {
      for (int c = 0; c < kMapSize; c += 5) {
        EXPECT_EQ(mirrored[r * kMapSize + c], map[r * kMapSize + kMapSize - 1 - c]);
        EXPECT_EQ(map[r * kMapSize + c], plain.maps[i * kMapCells + r * kMapSize + c]);
      }
    }
  }
  EXPECT_TRUE(some_vy) << "the scenes must carry velocities for the mirror to be checked";

  // A random dynamic model without --init; with a static init, the init widened.
  EXPECT_EQ(initialModel(job).header.gnn_widths.front(), 23);
  ArchitectureOptions a2;
  a2.hidden_widths = {6, 6};
  a2.gnn_out_channels = 4;
  a2.deconv1_channels = 4;
  const Model static_init = initRandomModel(a2, 4);
  saveModel(static_init, dir_ / "static.model");
  job.init = dir_ / "static.model";
  const Model init = initialModel(job);
  EXPECT_EQ(init.header.graph_schema, 2);
  EXPECT_EQ(init.header.gnn_widths.front(), 23);
  // Widened with zero weights: the static model's maps, whatever the velocities.
  const Engine widened(init), original(static_init);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(widened.infer(data.train.scenes[i]), original.infer(data.train.scenes[i]));
  }
  const TrainSummary s = runTraining(job, data, init);
  const Engine engine(loadModel(s.model));
  EXPECT_EQ(engine.header().graph_schema, 2);
  EXPECT_EQ(s.train_mse, engineMse(engine, plain));  // on the samples as bootstrapped
  EXPECT_EQ(s.dev_mse, engineMse(engine, data.dev));

  // A dynamic model cannot be narrowed back to the static schema.
  saveModel(init, dir_ / "dynamic.model");
  TrainJob narrow = job;
  narrow.schema = GraphSchema::Static;
  narrow.init = dir_ / "dynamic.model";
  EXPECT_THROW(initialModel(narrow), ConfigError);
}

}  // namespace
}  // namespace sngnn2d::training
