// Peers as the node's Status sees them, and robot ids on ROS 2 namespace topics:
//  - matched_map_readers / matched_scene_writers are what is matched now (current_count of the
//    matched-status events): a deleted reader or writer whose participant lives on leaves them
//    within a bounded time (docs/component.md, "Vanished peers");
//  - on rt/<ns>/scene the namespace names the robot: robot_id is ignored (empty is fine, another
//    id is answered as the namespace's robot and said once per namespace); on the native topic an
//    empty robot_id is rejected (docs/robustness.md).
#include <gtest/gtest.h>

#include <iostream>

#include "dds_test_util.hpp"

namespace sngnn2d::test {
namespace {

constexpr int kDomainBase = 67;  // 67..70 (the benchmark uses 61..66, Cyclone 71..)
constexpr auto kVanishLimit = 3s;

// Time from `vanish()` until `count()` is `before` again (nullopt: not within kVanishLimit).
std::optional<std::chrono::milliseconds> timeUntilBack(const std::function<std::uint32_t()>& count,
                                                       std::uint32_t before,
                                                       const std::function<void()>& vanish) {
  const auto t0 = std::chrono::steady_clock::now();
  vanish();
  if (!waitUntil([&] { return count() == before; }, kVanishLimit)) return std::nullopt;
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                               t0);
}

TEST(Peers, DeletedMapReaderLeavesMatchedMapReadersWhileItsParticipantLives) {
  NodeClientRig rig(kDomainBase, testConfig(), clientOptions("peer_a"));
  ASSERT_TRUE(rig.matched());
  const auto readers = [&] { return rig.node.status().matched_map_readers; };
  const std::uint32_t before = readers();
  auto extra = std::make_unique<TestReader<comp::KeyedCostMapPubSubType>>(
      *rig.app_participant, "sngnn2d/costmap", "sngnn2d_realtime");
  ASSERT_TRUE(extra->waitForMatch());
  ASSERT_TRUE(waitUntil([&] { return readers() == before + 1; }))
      << "the node never counted the second reader: " << readers();
  // Twice: a count made of +1/-1 changes or of total_count would drift.
  for (int round = 0; round < 2; ++round) {
    const auto took = timeUntilBack(readers, before, [&] { extra.reset(); });
    ASSERT_TRUE(took.has_value()) << "round " << round << ": a deleted reader is still counted "
                                  << "after 3 s: matched_map_readers = " << readers();
    std::cout << "deleted Fast DDS map reader left matched_map_readers after " << took->count()
              << " ms\n";
    if (round == 0) {
      extra = std::make_unique<TestReader<comp::KeyedCostMapPubSubType>>(
          *rig.app_participant, "sngnn2d/costmap", "sngnn2d_realtime");
      ASSERT_TRUE(extra->waitForMatch());
      ASSERT_TRUE(waitUntil([&] { return readers() == before + 1; })) << readers();
    }
  }
  // The client's own reader still counts, and still gets its maps.
  EXPECT_EQ(readers(), before);
  EXPECT_TRUE(rig.client.request(makeScene(1)).has_value());
}

TEST(Peers, DeletedSceneWriterLeavesMatchedSceneWritersWhileItsParticipantLives) {
  NodeClientRig rig(kDomainBase + 1, testConfig(), clientOptions("peer_b"));
  ASSERT_TRUE(rig.matched());
  const auto writers = [&] { return rig.node.status().matched_scene_writers; };
  const std::uint32_t before = writers();
  auto extra = std::make_unique<TestWriter<comp::KeyedScenePubSubType>>(
      *rig.app_participant, "sngnn2d/scene", "sngnn2d_realtime");
  ASSERT_TRUE(extra->waitForMatch());
  ASSERT_TRUE(waitUntil([&] { return writers() == before + 1; })) << writers();
  const auto took = timeUntilBack(writers, before, [&] { extra.reset(); });
  ASSERT_TRUE(took.has_value()) << "a deleted scene writer is still counted after 3 s: "
                                << "matched_scene_writers = " << writers();
  std::cout << "deleted Fast DDS scene writer left matched_scene_writers after " << took->count()
            << " ms\n";
}

TEST(Peers, DeletedParticipantLeavesMatchedMapReaders) {
  NodeClientRig rig(kDomainBase + 3, testConfig(), clientOptions("peer_c"));
  ASSERT_TRUE(rig.matched());
  const auto readers = [&] { return rig.node.status().matched_map_readers; };
  const std::uint32_t before = readers();
  auto participant = testParticipant(kDomainBase + 3);
  auto extra = std::make_unique<TestReader<comp::KeyedCostMapPubSubType>>(
      *participant, "sngnn2d/costmap", "sngnn2d_realtime");
  ASSERT_TRUE(extra->waitForMatch());
  ASSERT_TRUE(waitUntil([&] { return readers() == before + 1; })) << readers();
  const auto took = timeUntilBack(readers, before, [&] {
    extra.reset();  // entities first, as any application must, then the participant
    participant.reset();
  });
  ASSERT_TRUE(took.has_value()) << "a deleted participant's reader is still counted after 3 s: "
                                << "matched_map_readers = " << readers();
  std::cout << "deleted Fast DDS participant left matched_map_readers after " << took->count()
            << " ms\n";
}

// A logger that keeps the warnings it is given.
struct WarningLog {
  std::shared_ptr<comp::Logger> logger() {
    return std::make_shared<comp::Logger>(comp::LogLevel::Warning,
                                          [this](comp::LogLevel level, const std::string& m) {
                                            std::lock_guard lock(mutex);
                                            if (level == comp::LogLevel::Warning)
                                              lines.push_back(m);
                                          });
  }
  int count(const std::string& text) const {
    std::lock_guard lock(mutex);
    return static_cast<int>(std::count_if(lines.begin(), lines.end(), [&](const std::string& l) {
      return l.find(text) != std::string::npos;
    }));
  }
  mutable std::mutex mutex;
  std::vector<std::string> lines;
};

TEST(Peers, Ros2SceneRobotIdIsIgnoredTheNamespaceNamesTheRobot) {
  loadTestQos();
  comp::ComponentConfig config = testConfig();
  config.ros2_namespaces = {"robot9"};
  config.outputs.ros2_costmap_raw = true;
  WarningLog log;
  auto node_participant = testParticipant(kDomainBase + 2);
  comp::Component node(*node_participant, config, testEngine(), log.logger());
  auto app = testParticipant(kDomainBase + 2);
  TestWriter<comp::msg::Scene_PubSubType> writer(*app, "rt/robot9/scene", "sngnn2d_ros2_default");
  TestReader<comp::msg::CostMap_PubSubType> raw(*app, "rt/robot9/costmap_raw",
                                                "sngnn2d_ros2_default");
  ASSERT_TRUE(writer.waitForMatch() && raw.waitForMatch());
  ASSERT_TRUE(waitUntil([&] {
    const auto s = node.status();
    return s.matched_scene_writers > 0 && s.matched_map_readers > 0;
  }));
  // Empty (what a ROS 2 writer sends), another robot's id twice, the namespace's own id: every
  // one is answered as robot9, nothing is rejected, the foreign id is said once.
  const std::vector<std::pair<std::string, std::uint32_t>> sent = {
      {"", 1}, {"other", 2}, {"other", 3}, {"robot9", 4}};
  for (const auto& [robot_id, seq] : sent) {
    auto scene = sceneMsg<comp::msg::Scene_>(makeScene(static_cast<int>(seq)), robot_id, seq);
    ASSERT_TRUE(writer.write(scene));
    const auto map = raw.waitFor([&](const auto& m) { return m.sequence_number() == seq; });
    ASSERT_TRUE(map.has_value()) << "scene " << seq << " with robot_id '" << robot_id
                                 << "' was not answered";
    EXPECT_EQ(map->robot_id().to_string(), "robot9") << "scene " << seq;
  }
  const auto s = node.status();
  EXPECT_EQ(s.rejected_invalid, 0u) << s.last_error;
  EXPECT_EQ(log.count("robot_id 'other'"), 1) << "the foreign robot_id must be said exactly once";
  EXPECT_EQ(log.count("has robot_id"), 1) << "an empty or the namespace's own id is not a warning";

  // On the native topic an empty robot_id names no robot: rejected, with the reason.
  comp::CostMapClient client(*app, clientOptions("robot9"));
  ASSERT_TRUE(client.waitForNode(10s));
  ASSERT_TRUE(waitUntil([&] { return node.status().matched_scene_writers > 1; }));
  auto keyed = sceneMsg<comp::msg::KeyedScene_>(makeScene(), "", 5);
  ASSERT_NO_THROW(client.publish(keyed));
  ASSERT_TRUE(waitUntil([&] { return node.status().rejected_invalid == 1; }));
  EXPECT_NE(node.status().last_error.find("robot_id is empty"), std::string::npos)
      << node.status().last_error;
}

}  // namespace
}  // namespace sngnn2d::test
