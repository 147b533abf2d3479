// `sngnn2d generate` and `sngnn2d bootstrap` as scripts call them (scripts/train-all.sh): the
// real binary run as a process, on a few scenes. The static output is pinned; the dynamic one is
// checked against the library's teacher.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_test_util.hpp"
#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/teacher.hpp"

namespace fs = std::filesystem;

namespace {

using sngnn2d::test::runTool;
using sngnn2d::test::slurp;

fs::path freshDir(const std::string& name) {
  return sngnn2d::test::freshDir("bootstrap_cli", name);
}

const std::string kModel1d = std::string(SNGNN2D_SOURCE_DIR) + "/models/sngnn1d.model";

TEST(GenerateCli, WithoutMotionWritesTheBytesOfEarlierVersions) {
  // The same pin as tests/training/test_generator.cpp, through the command line.
  const fs::path dir = freshDir("static");
  ASSERT_EQ(runTool("generate --count 300 --seed 2025 --room-style socnav1 --out " +
                        (dir / "s.jsonl").string(),
                    dir / "log"),
            0)
      << slurp(dir / "log");
  const std::string bytes = slurp(dir / "s.jsonl");
  EXPECT_EQ(bytes.size(), 284270u);
  EXPECT_EQ(sngnn2d::crc32(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()),
            0xb027f65cU);
  EXPECT_EQ(runTool("generate --count 3 --seed 1 --speed-max 2 --out " + (dir / "x.jsonl").string(),
                    dir / "log"),
            2)
      << "--speed-max needs --motion";
  fs::remove_all(dir);
}

TEST(BootstrapCli, DynamicRunRecordsTheTeacherResumesAndRefusesOtherSettings) {
  const fs::path dir = freshDir("dynamic");
  const std::string scenes = (dir / "scenes.jsonl").string();
  const std::string out = (dir / "bs").string();
  ASSERT_EQ(runTool("generate --count 6 --seed 2025 --room-style socnav1 --motion "
                    "--standing-fraction 0.2 --out " +
                        scenes,
                    dir / "log"),
            0)
      << slurp(dir / "log");
  EXPECT_NE(slurp(scenes).find("\"vx\""), std::string::npos) << "someone walks";
  const std::string common =
      "bootstrap --model " + kModel1d + " --scenes " + scenes + " --out " + out +
      " --shard-size 2 --threads 1 --dynamic --horizon-times 0,0.5,1,2 --tau 1.25";
  ASSERT_EQ(runTool(common, dir / "log"), 0) << slurp(dir / "log");
  EXPECT_NE(slurp(dir / "log").find("dynamic teacher"), std::string::npos) << slurp(dir / "log");

  std::ifstream in(dir / "bs" / "index.json");
  const nlohmann::json index = nlohmann::json::parse(in);
  ASSERT_TRUE(index.contains("teacher")) << index.dump();
  EXPECT_EQ(index["teacher"]["times_s"].get<std::vector<double>>(),
            (std::vector<double>{0.0, 0.5, 1.0, 2.0}));
  EXPECT_EQ(index["teacher"]["tau_s"].get<double>(), 1.25);

  // The maps are the library teacher's labels of the scenes as written, velocities included.
  const std::vector<sngnn2d::training::BootstrapSample> set =
      sngnn2d::training::readBootstrapSet(dir / "bs");
  const std::vector<sngnn2d::SocNav1Record> records = sngnn2d::readSocNav1File(scenes);
  ASSERT_EQ(set.size(), records.size());
  sngnn2d::training::TeacherOptions options;
  options.times_s = {0.0, 0.5, 1.0, 2.0};
  options.tau_s = 1.25;
  sngnn2d::training::DynamicTeacher teacher(sngnn2d::loadModel(kModel1d), options);
  for (std::size_t i = 0; i < set.size(); ++i) {
    ASSERT_TRUE(records[i].scene.has_value());
    EXPECT_EQ(sngnn2d::toSocNav1(set[i].scene), sngnn2d::toSocNav1(*records[i].scene)) << i;
    EXPECT_TRUE(set[i].map == teacher.label(*records[i].scene)) << "scene " << i;
  }

  // A killed run (a shard lost) refuses other teacher settings and a static resume, then resumes.
  fs::remove(dir / "bs" / sngnn2d::training::shardName(1));
  const std::string base = "bootstrap --model " + kModel1d + " --scenes " + scenes + " --out " +
                           out + " --shard-size 2 --threads 1";
  EXPECT_EQ(runTool(base + " --dynamic --horizon-times 0,0.5,1,2 --tau 1.5", dir / "log"), 2);
  EXPECT_NE(slurp(dir / "log").find("\"tau_s\":1.25"), std::string::npos) << slurp(dir / "log");
  EXPECT_EQ(runTool(base, dir / "log"), 2) << "a static run over a dynamic folder";
  EXPECT_FALSE(fs::exists(dir / "bs" / sngnn2d::training::shardName(1)));
  ASSERT_EQ(runTool(common, dir / "log"), 0) << slurp(dir / "log");
  EXPECT_NE(slurp(dir / "log").find("4 resumed"), std::string::npos) << slurp(dir / "log");
  EXPECT_TRUE(fs::exists(dir / "bs" / sngnn2d::training::shardName(1)));

  // Teacher options without --dynamic, or unusable ones, are usage errors.
  EXPECT_EQ(runTool(base + " --tau 2", dir / "log"), 2);
  EXPECT_EQ(runTool(base + " --dynamic --horizon-times 0.5,1", dir / "log"), 2)
      << slurp(dir / "log");
  fs::remove_all(dir);
}

}  // namespace
