// The dynamic student's commands as scripts/train-all.sh runs them (step 7), through the real
// binary on a few scenes: train-2d --graph-schema dynamic --mirror --extra-train --init <static
// model>, then graph --model, infer and eval on the result; and the refusals of a model that does
// not fit its schema.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_util.hpp"
#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/model.hpp"

namespace fs = std::filesystem;

namespace {

using sngnn2d::test::runTool;
using sngnn2d::test::slurp;

fs::path freshDir(const std::string& name) {
  return sngnn2d::test::freshDir("student_cli", name);
}

const std::string kModels = std::string(SNGNN2D_SOURCE_DIR) + "/models/";

TEST(StudentCli, TrainsADynamicModelFromTheStaticOneAndEveryCommandTakesIt) {
  const fs::path dir = freshDir("train");
  const std::string scenes = (dir / "scenes.jsonl").string();
  ASSERT_EQ(runTool("generate --count 6 --seed 2025 --room-style socnav1 --motion "
                    "--standing-fraction 0 --out " +
                        scenes,
                    dir / "log"),
            0)
      << slurp(dir / "log");
  const std::string bs = (dir / "bs").string();
  ASSERT_EQ(
      runTool("bootstrap --model " + kModels + "sngnn1d.model --scenes " + scenes + " --out " + bs +
                  " --shard-size 3 --threads 2 --dynamic --horizon-times 0,1",
              dir / "log"),
      0)
      << slurp(dir / "log");
  const fs::path out = dir / "run";
  ASSERT_EQ(runTool("train-2d --train " + bs + " --extra-train " + bs + " --dev " + bs + " --out " +
                        out.string() + " --graph-schema dynamic --mirror --init " + kModels +
                        "sngnn2d.model --epochs 1 --batch 4 --threads 2",
                    dir / "train.log"),
            0)
      << slurp(dir / "train.log");
  EXPECT_NE(slurp(dir / "train.log").find("24 training samples, 6 dev samples"), std::string::npos)
      << "the 6 scenes and their mirrors, twice (--extra-train): " << slurp(dir / "train.log");
  const std::string model = (out / "best.model").string();
  const sngnn2d::Model m = sngnn2d::loadModel(model);
  EXPECT_EQ(m.header.graph_schema, 2);
  EXPECT_EQ(m.header.gnn_widths.front(), 23);
  EXPECT_TRUE(m.header.trained);

  ASSERT_EQ(runTool("graph --model " + model + " --scenes " + scenes, dir / "log"), 0)
      << slurp(dir / "log");
  const std::string graph = slurp(dir / "log");
  EXPECT_NE(graph.find("graph_schema 2 (dynamic, 23 node features), gnn_widths 23 24"),
            std::string::npos)
      << graph;
  EXPECT_NE(graph.find("23 features per node"), std::string::npos) << graph;

  ASSERT_EQ(runTool("infer --model " + model + " --scenes " + scenes + " --format npy --out " +
                        (dir / "maps").string(),
                    dir / "log"),
            0)
      << slurp(dir / "log");
  EXPECT_TRUE(fs::exists(dir / "maps" / "gen-2025-0.npy")) << slurp(dir / "log");

  ASSERT_EQ(runTool("eval --model " + model + " --data " + bs, dir / "eval.json"), 0)
      << slurp(dir / "eval.json");
  const auto eval = nlohmann::json::parse(slurp(dir / "eval.json"));
  EXPECT_EQ(eval.at("graph_schema"), 2);
  EXPECT_EQ(eval.at("n"), 6);
  fs::remove_all(dir);
}

TEST(StudentCli, AModelThatDoesNotFitItsSchemaIsRefusedWithExitStatus3) {
  const fs::path dir = freshDir("refuse");
  const std::string model = (dir / "d.model").string();
  ASSERT_EQ(runTool("init-model --seed 1 --graph-schema dynamic --out " + model, dir / "log"), 0)
      << slurp(dir / "log");
  EXPECT_NE(slurp(dir / "log").find("graph schema 2 (dynamic, 23 node features)"),
            std::string::npos)
      << slurp(dir / "log");
  // The same file claiming the static schema: length and CRC fixed, only the key differs.
  std::ifstream in(model, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  std::uint32_t len = 0;
  std::memcpy(&len, bytes.data() + 12, 4);
  std::string header(bytes.begin() + 16, bytes.begin() + 16 + len);
  const auto at = header.find("\"graph_schema\":2");
  ASSERT_NE(at, std::string::npos) << header;
  bytes[16 + at + std::strlen("\"graph_schema\":")] = '1';
  const std::uint32_t crc = sngnn2d::crc32(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
  const std::string bad = (dir / "claims-static.model").string();
  std::ofstream(bad, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  const std::string scenes = std::string(SNGNN2D_SOURCE_DIR) + "/examples/scenes/demo.jsonl";
  EXPECT_EQ(
      runTool("infer --model " + bad + " --scenes " + scenes + " --out " + (dir / "maps").string(),
              dir / "log"),
      3);
  const std::string message = slurp(dir / "log");
  EXPECT_NE(message.find(bad), std::string::npos) << message;
  EXPECT_NE(message.find("gnn_widths[0] = 23 does not match graph_schema 1 (static, 21 node "
                         "features), which needs 21"),
            std::string::npos)
      << message;
  EXPECT_EQ(runTool("graph --model " + bad + " --scenes " + scenes, dir / "log"), 3);
  fs::remove_all(dir);
}

}  // namespace
