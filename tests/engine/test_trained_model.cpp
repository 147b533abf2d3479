// The shipped SNGNN-2D model against scenes whose answer is obvious (docs/conventions.md):
// a person on the robot's left must raise the cost on the left, not on the right; a person
// ahead must raise the cost ahead; an empty room is cheap near the robot. Skips with a message
// when models/sngnn2d.model is absent (it is committed; a checkout without it has no model).
#include <gtest/gtest.h>

#include <filesystem>

#include "cost_probe.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/engine.hpp"

namespace sngnn2d {
namespace {

const std::filesystem::path kModel =
    std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn2d.model";

using test::meanCost;
using test::room;

class TrainedModel : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kModel)) GTEST_SKIP() << "no trained model at " << kModel;
    engine_ = std::make_unique<Engine>(loadModel(kModel));
    ASSERT_TRUE(engine_->header().trained);
  }
  std::unique_ptr<Engine> engine_;
};

TEST_F(TrainedModel, APersonOnTheLeftRaisesCostOnTheLeft) {
  Scene s = room();
  s.humans = {{1, 0.0, 1.5, -M_PI / 2}};  // 1.5 m to the left, facing the robot
  const MapF with = engine_->infer(s);
  const MapF without = engine_->infer(room());
  // Near the person (left) the cost rises; at the mirror place on the right it does not rise
  // as much.
  const double left_rise = meanCost(with, 0.0, 1.0, 0.5) - meanCost(without, 0.0, 1.0, 0.5);
  const double right_rise = meanCost(with, 0.0, -1.0, 0.5) - meanCost(without, 0.0, -1.0, 0.5);
  EXPECT_GT(left_rise, 0.05) << "left rise " << left_rise;
  EXPECT_GT(left_rise, right_rise + 0.05) << "left " << left_rise << " right " << right_rise;
}

TEST_F(TrainedModel, APersonAheadRaisesCostAheadMoreThanBehind) {
  Scene s = room();
  s.humans = {{1, 2.0, 0.0, M_PI}};  // 2 m ahead, facing the robot
  const MapF with = engine_->infer(s);
  const MapF without = engine_->infer(room());
  const double ahead = meanCost(with, 1.5, 0.0, 0.5) - meanCost(without, 1.5, 0.0, 0.5);
  const double behind = meanCost(with, -1.5, 0.0, 0.5) - meanCost(without, -1.5, 0.0, 0.5);
  EXPECT_GT(ahead, behind + 0.05) << "ahead " << ahead << " behind " << behind;
}

TEST_F(TrainedModel, TheMapMirrorsWithTheScene) {
  Scene s = room();
  s.humans = {{1, 1.0, 1.2, -2.0}, {2, 2.0, 0.5, 1.0}};
  s.interactions = {{1, 2}};
  Scene m = s;
  for (auto& h : m.humans) {
    h.y = -h.y;
    h.yaw = -h.yaw;
  }
  for (auto& p : m.room) p.y() = -p.y();
  const MapF a = engine_->infer(s), b = engine_->infer(m);
  // Not exact (the model is learned, not built symmetric), but close: mean absolute difference
  // between the map and its mirror's mirror.
  double diff = 0.0;
  for (int r = 0; r < kMapSize; ++r)
    for (int c = 0; c < kMapSize; ++c) diff += std::abs(a(r, c) - b(r, kMapSize - 1 - c));
  EXPECT_LT(diff / kMapCells, 0.05);
}

}  // namespace
}  // namespace sngnn2d

namespace sngnn2d {
namespace {

// The writer and the reader agree with the files on disk: loading a shipped model and saving it
// again gives the same bytes (so a change to the byte I/O cannot silently change the format).
TEST(ShippedModels, RoundTripByteForByte) {
  for (const char* name : {"sngnn2d.model", "sngnn1d.model"}) {
    const auto path = std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shipped model at " << path;
    const std::vector<std::uint8_t> bytes = readFileBytes(path);
    EXPECT_EQ(saveModelToBytes(loadModelFromBytes(bytes)), bytes) << name;
  }
}

}  // namespace
}  // namespace sngnn2d
