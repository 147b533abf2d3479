// A tiny end-to-end run of the training pipeline on real SocNav1 data: SNGNN-1D on a few hundred
// rated scenes, a bootstrapped set of generated scenes sampled from it, SNGNN-2D on that set.
// Each training must lower its dev loss by a stated factor and leave a model file that loads in
// the engine. Skips with a message when SocNav1 is absent.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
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

}  // namespace
}  // namespace sngnn2d::training
