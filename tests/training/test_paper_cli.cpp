// Training on the paper schema (graph schema 3, the authors' graph) through the real binary, as
// scripts/train-all.sh --paper runs it: init-model --graph-schema paper, train-2d --graph-schema
// paper for one epoch on a tiny static bootstrap folder, then eval on the result; and the refusal
// of a static --init model for a paper run (another graph: nothing to widen).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_util.hpp"
#include "sngnn2d/model.hpp"

namespace fs = std::filesystem;

namespace {

using sngnn2d::test::runTool;
using sngnn2d::test::slurp;

fs::path freshDir(const std::string& name) {
  return sngnn2d::test::freshDir("paper_cli", name);
}

const std::string kModels = std::string(SNGNN2D_SOURCE_DIR) + "/models/";

// Six SocNav1-style scenes bootstrapped with the shipped SNGNN-1D (static teacher).
std::string bootstrapFolder(const fs::path& dir) {
  const std::string scenes = (dir / "scenes.jsonl").string();
  EXPECT_EQ(
      runTool("generate --count 6 --seed 2026 --room-style socnav1 --out " + scenes, dir / "log"),
      0)
      << slurp(dir / "log");
  const std::string bs = (dir / "bs").string();
  EXPECT_EQ(runTool("bootstrap --model " + kModels + "sngnn1d.model --scenes " + scenes +
                        " --out " + bs + " --shard-size 3 --threads 2",
                    dir / "log"),
            0)
      << slurp(dir / "log");
  return bs;
}

TEST(PaperCli, InitTrainAndEvalAPaperSchemaModel) {
  const fs::path dir = freshDir("train");
  const std::string bs = bootstrapFolder(dir);
  const std::string init = (dir / "init.model").string();
  ASSERT_EQ(runTool("init-model --seed 3 --graph-schema paper --out " + init, dir / "log"), 0)
      << slurp(dir / "log");
  EXPECT_NE(slurp(dir / "log").find("graph schema 3 (paper, 21 node features)"), std::string::npos)
      << slurp(dir / "log");

  const fs::path out = dir / "run";
  ASSERT_EQ(
      runTool("train-2d --train " + bs + " --dev " + bs + " --out " + out.string() +
                  " --graph-schema paper --init " + init + " --epochs 1 --batch 4 --threads 2",
              dir / "train.log"),
      0)
      << slurp(dir / "train.log");
  EXPECT_NE(slurp(dir / "train.log").find("6 training samples, 6 dev samples"), std::string::npos)
      << slurp(dir / "train.log");
  const std::string model = (out / "best.model").string();
  const sngnn2d::Model m = sngnn2d::loadModel(model);
  EXPECT_EQ(m.header.graph_schema, 3);
  EXPECT_EQ(m.header.num_relations, 30);
  EXPECT_EQ(m.header.gnn_widths.front(), 21);
  EXPECT_EQ(m.header.position_scale_m, 5.0);
  EXPECT_EQ(m.header.count_scale, 1.0);
  EXPECT_TRUE(m.header.trained);
  // Training moved the weights away from the initial model's.
  const sngnn2d::Model m0 = sngnn2d::loadModel(init);
  EXPECT_NE(m.tensor("gnn.0.coeff").data, m0.tensor("gnn.0.coeff").data);

  ASSERT_EQ(runTool("eval --model " + model + " --data " + bs, dir / "eval.json"), 0)
      << slurp(dir / "eval.json");
  const auto eval = nlohmann::json::parse(slurp(dir / "eval.json"));
  EXPECT_EQ(eval.at("graph_schema"), 3);
  EXPECT_EQ(eval.at("n"), 6);

  // Without --init: random weights of the paper schema, as train-all.sh --paper trains.
  const fs::path out2 = dir / "run-random";
  ASSERT_EQ(runTool("train-2d --train " + bs + " --dev " + bs + " --out " + out2.string() +
                        " --graph-schema paper --epochs 1 --batch 4 --threads 2",
                    dir / "train2.log"),
            0)
      << slurp(dir / "train2.log");
  EXPECT_EQ(sngnn2d::loadModel(out2 / "best.model").header.graph_schema, 3);

  // A static --init model for a paper run: refused with exit status 3, naming both schemas.
  EXPECT_EQ(runTool("train-2d --train " + bs + " --dev " + bs + " --out " +
                        (dir / "refused").string() + " --graph-schema paper --init " + kModels +
                        "sngnn2d.model --epochs 1 --threads 2",
                    dir / "refused.log"),
            3);
  const std::string refused = slurp(dir / "refused.log");
  EXPECT_NE(refused.find("graph schema 1 (static, 21 node features) cannot be made one of schema "
                         "3 (paper, 21 node features)"),
            std::string::npos)
      << refused;
  fs::remove_all(dir);
}

}  // namespace
