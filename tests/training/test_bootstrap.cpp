#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/generator.hpp"

namespace sngnn2d::training {
namespace {

Model model1d() {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  arch.hidden_widths = {12, 12, 12};
  return initRandomModel(arch, 5);
}

Scene shifted(const Scene& s, const Point2& by) {
  Scene out = s;
  for (auto& h : out.humans) {
    h.x -= by.x();
    h.y -= by.y();
  }
  for (auto& o : out.objects) {
    o.x -= by.x();
    o.y -= by.y();
  }
  for (auto& p : out.room) p -= by;
  return out;
}

TEST(MapSampler, EachCellIsTheScoreOfTheSceneShiftedToIt) {
  const Model m = model1d();
  const Engine engine(m);
  MapSampler sampler(m, 700);  // a batch that does not divide 5329
  for (std::uint64_t index : {0u, 1u, 2u}) {
    const Scene s = generateScene(77, index);
    const MapF map = sampler.sample(s);
    EXPECT_NEAR(map(kCentreCell, kCentreCell), engine.score(s), 1e-5);
    std::mt19937 rng(static_cast<unsigned>(index));
    for (int k = 0; k < 10; ++k) {
      const CellIndex c{static_cast<int>(rng() % kMapSize), static_cast<int>(rng() % kMapSize)};
      EXPECT_NEAR(map(c.row, c.col), engine.score(shifted(s, cellCentre(c))), 1e-5)
          << "scene " << index << " cell (" << c.row << ", " << c.col << ")";
    }
  }
}

TEST(MapSampler, RejectsA2DModelAndInvalidScenes) {
  EXPECT_THROW(MapSampler(initRandomModel({}, 1)), std::invalid_argument);
  MapSampler sampler(model1d());
  Scene bad;
  bad.humans = {{1, std::nan(""), 0, 0}};
  EXPECT_THROW(sampler.sample(bad), std::invalid_argument);
}

TEST(BootstrapShard, RoundTripAndCorruptionIsDetected) {
  MapSampler sampler(model1d());
  std::vector<BootstrapSample> samples;
  for (std::uint32_t k = 0; k < 3; ++k) {
    BootstrapSample s;
    s.scene_index = 10 + k;
    s.scene = generateScene(3, k);
    s.map = sampler.sample(s.scene);
    samples.push_back(std::move(s));
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("sngnn2d_shard_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / shardName(0);
  writeShard(path, samples);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const auto back = readShard(path);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back[k].scene_index, samples[k].scene_index);
    EXPECT_TRUE(back[k].map == samples[k].map);
    EXPECT_EQ(back[k].scene.humans.size(), samples[k].scene.humans.size());
  }
  {  // flip one byte in the middle
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(path) / 2));
    f.put('\x7f');
  }
  EXPECT_THROW(readShard(path), std::runtime_error);
  std::filesystem::remove_all(dir);
}

std::string bytesOf(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(BootstrapShard, AResumedShardIsByteForByteTheOneAFullRunWrites) {
  // A full run writes two shards; a "killed" run lost the second; resuming rewrites it with a
  // fresh sampler, as the bootstrap command does. The files must be identical.
  const Model m = model1d();
  const auto dir =
      std::filesystem::temp_directory_path() / ("sngnn2d_resume_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto shardOf = [&](MapSampler& sampler, std::uint32_t first) {
    std::vector<BootstrapSample> samples;
    for (std::uint32_t k = first; k < first + 2; ++k) {
      BootstrapSample s;
      s.scene_index = k;
      s.scene = generateScene(21, k);
      s.map = sampler.sample(s.scene);
      samples.push_back(std::move(s));
    }
    return samples;
  };
  MapSampler full(m);
  writeShard(dir / shardName(0), shardOf(full, 0));
  writeShard(dir / shardName(1), shardOf(full, 2));
  const std::string second = bytesOf(dir / shardName(1));
  std::filesystem::remove(dir / shardName(1));
  MapSampler resumed(m, 333);  // another batch size must not change a single bit either
  writeShard(dir / shardName(1), shardOf(resumed, 2));
  EXPECT_EQ(bytesOf(dir / shardName(1)), second);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sngnn2d::training
