// sngnn2d_node as users run it: flags, exit codes, a scene answered across processes, a clean
// stop on SIGTERM. Domain ids 91..95.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>

#include "dds_test_util.hpp"
#include "matrix_compare.hpp"
#include "process_util.hpp"
#include "sngnn2d/socnav1.hpp"

namespace sngnn2d::test {
namespace {

namespace fs = std::filesystem;

constexpr int kDomainBase = 91;

fs::path writeText(const std::string& name, const std::string& text) {
  const auto path =
      fs::temp_directory_path() / ("sngnn2d_node_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(Node, HelpExitsZero) {
  Process node({"--help"});
  EXPECT_EQ(node.wait(), 0);
  EXPECT_NE(node.output().find("--ros2-namespace"), std::string::npos);
}

TEST(Node, RefusesToStartWithoutAModel) {
  Process node({"--domain", "1"});
  EXPECT_EQ(node.wait(), 2);
  EXPECT_NE(node.output().find("no model"), std::string::npos) << node.output();
}

TEST(Node, BadArgumentsExitTwo) {
  Process unknown({"--model", "x", "--frobnicate"});
  EXPECT_EQ(unknown.wait(), 2);
  Process threads({"--model", testModelPath().string(), "--threads", "0"});
  EXPECT_EQ(threads.wait(), 2);
  EXPECT_NE(threads.output().find("threads = 0"), std::string::npos) << threads.output();
}

TEST(Node, UnloadableModelExitsThree) {
  const auto bad = writeText("bad.model", "this is not a model");
  Process node({"--model", bad.string()});
  EXPECT_EQ(node.wait(), 3);
  EXPECT_NE(node.output().find("cannot load model"), std::string::npos) << node.output();
  fs::remove(bad);
}

TEST(Node, MissingQosProfileIsNamed) {
  const auto yaml = writeText("typo.yaml", "qos: {costmap_writer: sngnn2d_realtme}\n");
  Process node({"--model", testModelPath().string(), "--config", yaml.string()});
  EXPECT_EQ(node.wait(), 2);
  EXPECT_NE(node.output().find("'sngnn2d_realtme' (qos.costmap_writer)"), std::string::npos)
      << node.output();
  fs::remove(yaml);
}

TEST(Node, AnswersAcrossProcessesAndStopsCleanlyOnSigterm) {
  const int domain = kDomainBase;
  const auto yaml = writeText("node.yaml",
                              "qos: {participant: sngnn2d_participant_localhost}\n"
                              "scene_expiry_s: 30\nstatus_period_s: 0.2\nlog_level: warning\n");
  Process node({"--model", testModelPath().string(), "--config", yaml.string(), "--domain",
                std::to_string(domain), "--ros2-namespace", "robot1"});
  auto app = testParticipant(domain);
  comp::CostMapClient client(*app, clientOptions("proc"));
  TestReader<comp::msg::Status_PubSubType> status(*app, "sngnn2d/status", "sngnn2d_reliable");
  ASSERT_TRUE(client.waitForNode(10s)) << node.output();
  // The node's reader knows our writer once its Status says so.
  ASSERT_TRUE(status.waitFor([](const auto& s) { return s.matched_scene_writers() > 0; }))
      << node.output();
  const auto map = client.request(makeScene());
  ASSERT_TRUE(map.has_value()) << node.output();
  EXPECT_EQ(map->sequence_number, 1u);
  EXPECT_TRUE(matricesNear(map->cost, expectedCost(makeScene()), 1e-6));
  node.signal(SIGTERM);
  EXPECT_EQ(node.wait(), 0) << node.output();
  fs::remove(yaml);
}

TEST(Node, RolloutRefusesAVelocityAwareModel) {
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Dynamic;
  const TemporaryFile dynamic{fs::temp_directory_path() /
                              ("sngnn2d_node_test_" + std::to_string(::getpid()) + "_dyn.model")};
  saveModel(initRandomModel(arch, 7), dynamic.path);
  Process node({"--model", dynamic.path.string(), "--rollout"});
  EXPECT_EQ(node.wait(), 3);
  EXPECT_NE(node.output().find("rollout needs a 2d model of graph schema"), std::string::npos)
      << node.output();
}

TEST(Node, RolloutServesTheRolloutMap) {
  const int domain = kDomainBase + 3;
  const auto yaml = writeText("rollout.yaml",
                              "qos: {participant: sngnn2d_participant_localhost}\n"
                              "scene_expiry_s: 30\nlog_level: warning\nrollout: true\n");
  Process node({"--model", testModelPath().string(), "--config", yaml.string(), "--domain",
                std::to_string(domain)});
  auto app = testParticipant(domain);
  comp::CostMapClient client(*app, clientOptions("rollout"));
  ASSERT_TRUE(client.waitForNode(10s)) << node.output();
  Scene walking = makeScene();
  walking.humans[2].vx = 1.0;  // the person at the object stands (motion.hpp); this one walks
  walking.interactions.pop_back();
  comp::msg::KeyedScene_ m;
  comp::sceneToMsg(walking, m);
  EngineOptions options;
  options.rollout = PredictionOptions{};
  const Engine rollout(loadModel(testModelPath()), options);
  const MapF expected = (1.0f - rollout.infer(comp::sceneFromMsg(m).scene).array()).matrix();
  const auto map = client.request(walking);
  ASSERT_TRUE(map.has_value()) << node.output();
  EXPECT_TRUE(matricesNear(map->cost, expected, 1e-6));
  EXPECT_FALSE(matricesNear(map->cost, expectedCost(walking), 1e-3))
      << "the rollout map equals the plain map: the walker's future is missing";
  node.signal(SIGTERM);
  EXPECT_EQ(node.wait(), 0) << node.output();
  fs::remove(yaml);
}

TEST(Node, StopsCleanlyOnSigint) {
  Process node({"--model", testModelPath().string(), "--domain", std::to_string(kDomainBase + 1)});
  ASSERT_TRUE(node.waitForOutput("ready on domain")) << node.output();
  node.signal(SIGINT);
  EXPECT_EQ(node.wait(), 0) << node.output();
  EXPECT_NE(node.output().find("stopping"), std::string::npos);
}

#if defined(SNGNN2D_SCENE_PLAYER_EXE) && defined(SNGNN2D_COSTMAP_VIEWER_EXE)
// The examples as a user runs them: scene_player -> sngnn2d_node -> costmap_viewer, three
// processes, native topic for two robots and the ROS 2 OccupancyGrid for a namespace.
TEST(Examples, PlayerNodeViewerLoop) {
  const int domain = kDomainBase + 2;
  const std::string d = std::to_string(domain);
  const std::string local = "sngnn2d_participant_localhost";
  const auto dir = fs::temp_directory_path() / ("sngnn2d_examples_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream jsonl(dir / "scenes.jsonl");
    for (int i = 0; i < 3; ++i) jsonl << toSocNav1(makeScene(i)) << "\n";
  }
  const auto yaml = writeText(
      "loop.yaml", "qos: {participant: " + local + "}\nscene_expiry_s: 30\nlog_level: warning\n");
  Process node({"--model", testModelPath().string(), "--config", yaml.string(), "--domain", d,
                "--ros2-namespace", "ns1"});
  ASSERT_TRUE(node.waitForOutput("ready on domain")) << node.output();
  Process viewer({"--domain", d, "--profile", local, "--out", (dir / "native").string(), "--count",
                  "2", "--npy"},
                 SNGNN2D_COSTMAP_VIEWER_EXE);
  Process grids({"--domain", d, "--profile", local, "--ros2-namespace", "ns1", "--out",
                 (dir / "ros2").string(), "--count", "1"},
                SNGNN2D_COSTMAP_VIEWER_EXE);
  ASSERT_TRUE(viewer.waitForOutput("listening on") && grids.waitForOutput("listening on"));
  // The players wait (--wait) for the node's reader, not a sleep. Two seconds of scenes, so the
  // viewers get their counts even when their own discovery of the node is slow on a busy machine.
  Process native_player({"--scenes", (dir / "scenes.jsonl").string(), "--domain", d, "--profile",
                         local, "--robot-id", "r1", "r2", "--count", "40", "--rate", "20",
                         "--writer-profile", "sngnn2d_realtime", "--wait", "15"},
                        SNGNN2D_SCENE_PLAYER_EXE);
  Process ros2_player({"--scenes", (dir / "scenes.jsonl").string(), "--domain", d, "--profile",
                       local, "--ros2-namespace", "ns1", "--count", "40", "--rate", "20",
                       "--writer-profile", "sngnn2d_ros2_default", "--wait", "15"},
                      SNGNN2D_SCENE_PLAYER_EXE);
  EXPECT_EQ(native_player.wait(), 0) << native_player.output();
  EXPECT_EQ(ros2_player.wait(), 0) << ros2_player.output();
  EXPECT_EQ(viewer.wait(), 0) << viewer.output();
  EXPECT_EQ(grids.wait(), 0) << grids.output();
  std::size_t png = 0, npy = 0;
  for (const auto& f : fs::directory_iterator(dir / "native")) {
    png += f.path().extension() == ".png";
    npy += f.path().extension() == ".npy";
  }
  EXPECT_EQ(png, 2u);
  EXPECT_EQ(npy, 2u);
  EXPECT_TRUE(fs::exists(dir / "ros2" / "ns1_1.png")) << grids.output();
  node.signal(SIGTERM);
  EXPECT_EQ(node.wait(), 0) << node.output();
  fs::remove_all(dir);
  fs::remove(yaml);
}
#endif

}  // namespace
}  // namespace sngnn2d::test
