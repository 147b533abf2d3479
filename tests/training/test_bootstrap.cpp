#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/generator.hpp"
#include "sngnn2d/training/teacher.hpp"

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

TEST(BootstrapShard, TheFormatIsTheDocumentedOne) {
  // A shard assembled byte by byte from the format in bootstrap.hpp (independently of the
  // writer): readShard reads it and writeShard writes exactly these bytes, so shards written by
  // earlier versions keep reading.
  BootstrapSample s;
  s.scene_index = 7;
  s.scene = generateScene(5, 1);
  s.map.resize(kMapSize, kMapSize);
  for (int c = 0; c < kMapCells; ++c) s.map.data()[c] = static_cast<float>(c) / kMapCells;
  std::vector<std::uint8_t> bytes = {'S', 'N', 'G', 'N', 'N', 'B', 'S', '1'};
  const auto u32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  };
  u32(1);   // version
  u32(1);   // count
  u32(73);  // map side
  u32(7);   // scene index
  const std::string json = toSocNav1(s.scene);
  u32(static_cast<std::uint32_t>(json.size()));
  bytes.insert(bytes.end(), json.begin(), json.end());
  for (int c = 0; c < kMapCells; ++c) {
    std::uint32_t bits;
    std::memcpy(&bits, s.map.data() + c, 4);
    u32(bits);
  }
  u32(crc32(bytes.data(), bytes.size()));

  const auto dir =
      std::filesystem::temp_directory_path() / ("sngnn2d_format_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "handmade.bin", std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  const auto back = readShard(dir / "handmade.bin");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].scene_index, 7u);
  EXPECT_TRUE(back[0].map == s.map);
  writeShard(dir / "written.bin", {s});
  std::ifstream in(dir / "written.bin", std::ios::binary);
  const std::vector<std::uint8_t> written((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
  EXPECT_EQ(written, bytes);
  std::filesystem::remove_all(dir);
}

// ---- runBootstrap ---------------------------------------------------------------------------

class BootstrapRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("sngnn2d_run_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    // Seven scenes; line 4 does not parse.
    scenes_ = generateScenes(21, 0, 6);
    std::ofstream out(dir_ / "scenes.jsonl");
    for (std::size_t i = 0; i < scenes_.size(); ++i) {
      if (i == 3) out << "{not json\n";
      out << toSocNav1(scenes_[i]) << "\n";
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  BootstrapJob job(const std::string& out) const {
    BootstrapJob j;
    j.model = model1d();
    j.scenes_file = dir_ / "scenes.jsonl";
    j.out_dir = dir_ / out;
    j.shard_size = 3;
    j.threads = 2;
    return j;
  }

  std::filesystem::path dir_;
  std::vector<Scene> scenes_;
};

TEST_F(BootstrapRun, WritesShardsAndATaggedIndexAndReportsProgress) {
  std::vector<BootstrapProgress> events;
  const BootstrapResult r =
      runBootstrap(job("bs"), [&](const BootstrapProgress& p) { events.push_back(p); });
  EXPECT_EQ(r.total, 7u);
  EXPECT_EQ(r.shards, 3u);
  EXPECT_EQ(r.sampled, 7u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.resumed, 0u);
  EXPECT_EQ(r.index, dir_ / "bs" / "index.json");

  std::ifstream in(r.index);
  const nlohmann::json index = nlohmann::json::parse(in);
  EXPECT_EQ(index.at("format"), std::string(kBootstrapFormat));
  EXPECT_EQ(index.at("num_scenes"), 7);
  EXPECT_EQ(index.at("shard_size"), 3);
  ASSERT_EQ(index.at("shards").size(), 3u);
  EXPECT_EQ(index.at("shards")[1].at("count"), 2);  // lines 4-6: line 4 was left out

  const std::vector<BootstrapSample> set = readBootstrapSet(dir_ / "bs");
  ASSERT_EQ(set.size(), 6u);
  MapSampler sampler(model1d());
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(set[i].scene_index, i < 3 ? i : i + 1) << "the scene's line in the file, from 0";
    EXPECT_TRUE(set[i].map == sampler.sample(scenes_[i])) << "sample " << i;
  }

  std::size_t skipped = 0, written = 0;
  for (const BootstrapProgress& p : events) {
    if (p.kind == BootstrapProgress::Kind::SceneSkipped) {
      ++skipped;
      EXPECT_NE(p.message.find("scenes.jsonl:4: skipped"), std::string::npos) << p.message;
    }
    if (p.kind == BootstrapProgress::Kind::ShardWritten) ++written;
  }
  EXPECT_EQ(skipped, 1u);
  EXPECT_EQ(written, 3u);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().done(), 7u);
  EXPECT_EQ(events.back().etaSeconds(), 0.0);
}

TEST_F(BootstrapRun, AResumedRunKeepsWholeShardsAndRewritesTheOthersIdentically) {
  runBootstrap(job("full"));
  runBootstrap(job("killed"));
  const auto killed = dir_ / "killed";
  std::filesystem::remove(killed / shardName(1));  // lost
  {                                                // torn
    std::fstream f(killed / shardName(2), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x7f');
  }
  const auto kept_time = std::filesystem::last_write_time(killed / shardName(0));
  BootstrapJob resume = job("killed");
  resume.threads = 1;
  resume.batch = 333;  // another batch and thread count must not change a bit
  std::vector<BootstrapProgress> events;
  const BootstrapResult r =
      runBootstrap(resume, [&](const BootstrapProgress& p) { events.push_back(p); });
  EXPECT_EQ(r.resumed, 3u);
  EXPECT_EQ(r.sampled, 4u);
  EXPECT_EQ(std::filesystem::last_write_time(killed / shardName(0)), kept_time);
  for (const char* name : {"shard-00000.bin", "shard-00001.bin", "shard-00002.bin"}) {
    EXPECT_EQ(bytesOf(killed / name), bytesOf(dir_ / "full" / name)) << name;
  }
  EXPECT_EQ(bytesOf(killed / "index.json"), bytesOf(dir_ / "full" / "index.json"));
  bool resuming = false, redone = false;
  for (const BootstrapProgress& p : events) {
    if (p.kind == BootstrapProgress::Kind::Resuming) resuming = p.resumed == 3;
    if (p.kind == BootstrapProgress::Kind::ShardRedone) {
      redone = p.message.find(shardName(2)) != std::string::npos;
    }
  }
  EXPECT_TRUE(resuming);
  EXPECT_TRUE(redone);
}

TEST_F(BootstrapRun, RefusesAFolderOfAnotherFormatOrOtherSettings) {
  runBootstrap(job("bs"));
  const auto index = dir_ / "bs" / "index.json";
  std::ifstream in(index);
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j["format"] = "sngnn2d-bootstrap-0";
  std::ofstream(index) << j.dump();
  for (int reader = 0; reader < 2; ++reader) {
    try {
      if (reader == 0) {
        runBootstrap(job("bs"));
      } else {
        readBootstrapSet(dir_ / "bs");
      }
      ADD_FAILURE() << "a folder of another format was accepted";
    } catch (const BootstrapFormatError& e) {
      EXPECT_EQ(e.file(), index);
      EXPECT_EQ(e.found(), "sngnn2d-bootstrap-0");
      EXPECT_EQ(e.expected(), kBootstrapFormat);
      const std::string m = e.what();
      EXPECT_NE(m.find(index.string()), std::string::npos) << m;
      EXPECT_NE(m.find("\"sngnn2d-bootstrap-0\""), std::string::npos) << m;
      EXPECT_NE(m.find("expected \"sngnn2d-bootstrap-1\""), std::string::npos) << m;
    }
  }
  j.erase("format");
  std::ofstream(index) << j.dump();
  try {
    readBootstrapSet(dir_ / "bs");
    ADD_FAILURE() << "an index without a format tag was accepted";
  } catch (const BootstrapFormatError& e) {
    EXPECT_EQ(e.found(), "");
    EXPECT_NE(std::string(e.what()).find("format tag missing"), std::string::npos) << e.what();
  }

  runBootstrap(job("other"));
  BootstrapJob other = job("other");
  other.shard_size = 2;  // the shards on disk hold other scenes
  EXPECT_THROW(runBootstrap(other), BootstrapError);
  other = job("other");
  other.shard_size = 0;
  EXPECT_THROW(runBootstrap(other), ConfigError);
  other = job("other");
  other.model = initRandomModel({}, 1);  // a 2d model
  EXPECT_THROW(runBootstrap(other), ConfigError);
}

// ---- The dynamic teacher in the driver ------------------------------------------------------

// With the shipped SNGNN-1D: a random model's maps are nearly flat, and then the present scene
// (w = 1) dominates every discounted future one, so walkers would not change its labels.
const Model& shipped1d() {
  static const Model model =
      loadModel(std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn1d.model");
  return model;
}

class DynamicBootstrapRun : public BootstrapRun {
 protected:
  void SetUp() override {
    BootstrapRun::SetUp();
    GeneratorOptions g;
    g.motion.enabled = true;
    g.motion.standing_fraction = 0.0;
    moving_ = generateScenes(21, 0, 5, g);
    std::ofstream out(dir_ / "moving.jsonl");
    for (const Scene& s : moving_) out << toSocNav1(s) << "\n";
  }
  BootstrapJob dynamicJob(const std::string& out, double tau = 1.5) const {
    BootstrapJob j = job(out);
    j.model = shipped1d();
    j.scenes_file = dir_ / "moving.jsonl";
    j.shard_size = 2;
    j.teacher = TeacherOptions{};
    j.teacher->tau_s = tau;
    return j;
  }
  std::vector<Scene> moving_;
};

TEST_F(DynamicBootstrapRun, LabelsWithTheTeacherAndRecordsItsSettings) {
  const BootstrapResult r = runBootstrap(dynamicJob("dyn"));
  EXPECT_EQ(r.sampled, 5u);
  EXPECT_EQ(r.failed, 0u);
  std::ifstream in(r.index);
  const nlohmann::json index = nlohmann::json::parse(in);
  ASSERT_TRUE(index.contains("teacher"));
  const nlohmann::json& t = index.at("teacher");
  EXPECT_EQ(t.at("rules"), "constant-velocity-1");
  EXPECT_EQ(t.at("times_s").get<std::vector<double>>(), TeacherOptions{}.times_s);
  EXPECT_EQ(t.at("tau_s").get<double>(), 1.5);
  EXPECT_EQ(t.at("heading_min_speed_mps").get<double>(), 0.1);
  EXPECT_EQ(t.at("wall_margin_m").get<double>(), TeacherOptions{}.wall_margin_m);

  const std::vector<BootstrapSample> set = readBootstrapSet(dir_ / "dyn");
  ASSERT_EQ(set.size(), 5u);
  DynamicTeacher teacher(shipped1d());
  MapSampler sampler(shipped1d());
  std::size_t differs = 0, walkers = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    EXPECT_TRUE(set[i].map == teacher.label(moving_[i])) << "sample " << i;
    differs += !(set[i].map == sampler.sample(moving_[i]));
    // The shard keeps the velocities (the student is trained from the shards).
    ASSERT_EQ(set[i].scene.humans.size(), moving_[i].humans.size());
    for (std::size_t h = 0; h < moving_[i].humans.size(); ++h) {
      EXPECT_NEAR(set[i].scene.humans[h].vx, moving_[i].humans[h].vx, 1e-12);
      EXPECT_NEAR(set[i].scene.humans[h].vy, moving_[i].humans[h].vy, 1e-12);
      walkers += moving_[i].humans[h].vx != 0.0 || moving_[i].humans[h].vy != 0.0;
    }
  }
  EXPECT_GT(walkers, 0u);
  EXPECT_GT(differs, 0u) << "walkers change some labels";
  EXPECT_GT(r.maps, r.sampled) << "a moving scene takes more than one sampled map";
}

TEST_F(DynamicBootstrapRun, RefusesToResumeWithOtherTeacherSettingsOrAStaticRun) {
  runBootstrap(dynamicJob("dyn"));
  std::filesystem::remove(dir_ / "dyn" / shardName(1));
  try {
    runBootstrap(dynamicJob("dyn", 2.0));
    ADD_FAILURE() << "a resume with tau 2 of a tau 1.5 folder was accepted";
  } catch (const BootstrapError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("\"tau_s\":1.5"), std::string::npos) << m;
    EXPECT_NE(m.find("\"tau_s\":2.0"), std::string::npos) << m;
  }
  BootstrapJob times = dynamicJob("dyn");
  times.teacher->times_s = {0.0, 1.0, 2.0};
  EXPECT_THROW(runBootstrap(times), BootstrapError);
  BootstrapJob as_static = dynamicJob("dyn");
  as_static.teacher.reset();
  EXPECT_THROW(runBootstrap(as_static), BootstrapError);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "dyn" / shardName(1))) << "nothing was done";
  // The same settings resume.
  const BootstrapResult r = runBootstrap(dynamicJob("dyn"));
  EXPECT_EQ(r.resumed, 3u);
  EXPECT_EQ(r.sampled, 2u);
  // And a static folder refuses a dynamic resume.
  BootstrapJob stat = job("static");
  runBootstrap(stat);
  BootstrapJob dyn_over_static = stat;
  dyn_over_static.teacher = TeacherOptions{};
  EXPECT_THROW(runBootstrap(dyn_over_static), BootstrapError);
  std::ifstream in(dir_ / "static" / "index.json");
  EXPECT_FALSE(nlohmann::json::parse(in).contains("teacher"));
}

TEST_F(DynamicBootstrapRun, RejectsUnusableTeacherOptions) {
  BootstrapJob j = dynamicJob("bad");
  j.teacher->times_s = {0.5};
  EXPECT_THROW(runBootstrap(j), ConfigError);
}

TEST_F(BootstrapRun, AShardTheIndexMiscountsIsAnError) {
  runBootstrap(job("bs"));
  const auto index = dir_ / "bs" / "index.json";
  std::ifstream in(index);
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j["shards"][0]["count"] = 2;
  std::ofstream(index) << j.dump();
  EXPECT_THROW(readBootstrapSet(dir_ / "bs"), BootstrapError);
}

}  // namespace
}  // namespace sngnn2d::training
