// CostMapClient against a real Component on loopback participants (127.0.0.1 and shared memory),
// one domain id per test (81..89).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dds_test_util.hpp"
#include "matrix_compare.hpp"
#include "sngnn2d/component/costmap_client.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::test {
namespace {

constexpr int kDomainBase = 81;

// A node in its own participant and a client in another.
struct ClientRig : NodeClientRig {
  explicit ClientRig(int domain, comp::CostMapClientOptions options = {},
                     comp::ComponentConfig config = testConfig(),
                     std::shared_ptr<const Engine> engine = testEngine(),
                     comp::CostMapClient::Callback callback = nullptr)
      : NodeClientRig(domain, std::move(config), std::move(options), std::move(engine),
                      std::move(callback)) {}
};

comp::CostMapClientOptions options(const std::string& robot) {
  comp::CostMapClientOptions o;
  o.robot_id = robot;
  return o;
}

// Mean of a 5 x 5 block of cells around the cell containing (x, y) (robot frame).
double meanAround(const MapF& m, double x, double y) {
  const auto cell = cellAt(x, y);
  EXPECT_TRUE(cell.has_value());
  double sum = 0.0;
  for (int dr = -2; dr <= 2; ++dr) {
    for (int dc = -2; dc <= 2; ++dc) sum += m(cell->row + dr, cell->col + dc);
  }
  return sum / 25.0;
}

TEST(CostMapClient, RequestReturnsTheMapOfTheScene) {
  // The shipped trained model: a person on the robot's left must raise the cost on the left.
  const auto trained = std::make_shared<const Engine>(
      loadModel(std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn2d.model"));
  ClientRig rig(kDomainBase + 0, options("left"), testConfig(), trained);
  ASSERT_TRUE(rig.matched());
  Scene scene;
  scene.humans = {{1, 0.0, 1.2, -M_PI / 2, 0.0, 0.0}};  // 1.2 m to the left, facing the robot
  scene.room = {{-3.5, -3.5}, {3.5, -3.5}, {3.5, 3.5}, {-3.5, 3.5}};
  const auto reply = rig.client.request(scene);
  ASSERT_TRUE(reply.has_value()) << "no map for the scene";
  EXPECT_EQ(reply->robot_id, "left");
  ASSERT_EQ(reply->cost.rows(), kMapSize);
  ASSERT_EQ(reply->cost.cols(), kMapSize);
  const MapF expected = (1.0f - trained->infer(scene).array()).matrix();
  EXPECT_TRUE(matricesNear(reply->cost, expected, 1e-6));
  const double left = meanAround(reply->cost, 0.0, 1.2);
  const double right = meanAround(reply->cost, 0.0, -1.2);
  EXPECT_GT(left, right + 0.1) << "cost around the person " << left << ", mirrored " << right;
  // The message as received rides along.
  ASSERT_NE(reply->message, nullptr);
  EXPECT_EQ(reply->message->robot_id().to_string(), "left");
  EXPECT_EQ(reply->message->header().frame_id(), "base_link");
  EXPECT_EQ(reply->message->model().name(), trained->header().name);
  EXPECT_GE(reply->latency_us, 0.0);
}

TEST(CostMapClient, SequenceNumbersAreEchoed) {
  ClientRig rig(kDomainBase + 1, options("seq"));
  ASSERT_TRUE(rig.matched());
  const auto first = rig.client.request(makeScene(0));
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->sequence_number, 1u);
  EXPECT_EQ(first->message->sequence_number(), 1u);
  const auto second = rig.client.request(makeScene(1));
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->sequence_number, 2u);
  EXPECT_TRUE(matricesNear(second->cost,
                           (1.0f - testEngine()->infer(makeScene(1)).array()).matrix(), 1e-6));
  // send() returns the number the map echoes.
  const std::uint32_t n = rig.client.send(makeScene(2));
  EXPECT_EQ(n, 3u);
  const auto third = rig.client.waitFor(n, 10s);
  ASSERT_TRUE(third.has_value());
  EXPECT_EQ(third->sequence_number, n);
  // Nothing answers a number not sent yet.
  EXPECT_FALSE(rig.client.waitFor(n + 1, 200ms).has_value());
}

TEST(CostMapClient, PreparedMessageInAnotherFrameIsAnswered) {
  ClientRig rig(kDomainBase + 2, options("framed"));
  ASSERT_TRUE(rig.matched());
  // The robot at (2, 1) facing +y of "map"; one person 1 m ahead of it, in a room around it.
  const double tx = 2.0, ty = 1.0, yaw = M_PI / 2;
  auto toWorld = [&](const Point2& p) {
    return Point2(tx + std::cos(yaw) * p.x() - std::sin(yaw) * p.y(),
                  ty + std::sin(yaw) * p.x() + std::cos(yaw) * p.y());
  };
  Scene robot_frame;
  robot_frame.humans = {{1, 1.0, 0.0, M_PI, 0.0, 0.0}};
  robot_frame.room = {{-3.5, -3.5}, {3.5, -3.5}, {3.5, 3.5}, {-3.5, 3.5}};
  Scene world = robot_frame;
  const Point2 h = toWorld({1.0, 0.0});
  world.humans[0].x = h.x();
  world.humans[0].y = h.y();
  world.humans[0].yaw += yaw;
  for (auto& w : world.room) w = toWorld(w);
  comp::msg::KeyedScene_ m;
  comp::sceneToMsg(world, m);
  m.header().frame_id("map");
  m.robot_pose().position().x(tx);
  m.robot_pose().position().y(ty);
  m.robot_pose().orientation(comp::quaternionFromYaw(yaw));
  const auto reply = rig.client.request(m);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->message->scene_frame_id(), "map");
  // Walls travel as float32 (geometry_msgs/Polygon): a few micrometres of difference.
  EXPECT_TRUE(
      matricesNear(reply->cost, (1.0f - testEngine()->infer(robot_frame).array()).matrix(), 1e-3));
}

TEST(CostMapClient, UnmatchedClientGivesUpAfterAttemptsTimesTimeout) {
  loadTestQos();
  auto participant = testParticipant(kDomainBase + 3);  // no node on this domain
  comp::CostMapClientOptions o = options("alone");
  o.reply_timeout_s = 0.2;
  o.attempts = 3;
  comp::CostMapClient client(*participant, o);
  EXPECT_FALSE(client.waitForNode(100ms));
  EXPECT_EQ(client.matchedSceneReaders(), 0);
  EXPECT_EQ(client.matchedMapWriters(), 0);
  const auto start = std::chrono::steady_clock::now();
  const auto reply = client.request(makeScene());
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_FALSE(reply.has_value());
  EXPECT_GE(waited, 0.6 - 0.01);  // three attempts of 0.2 s
  EXPECT_LT(waited, 3.0);
  EXPECT_EQ(client.received(), 0u);
  EXPECT_FALSE(client.latest().has_value());
  // Each attempt used a new number.
  EXPECT_EQ(client.send(makeScene()), 4u);
}

TEST(CostMapClient, CallbackAndLatestSeeEveryMapOfTheRobot) {
  std::mutex mutex;
  std::vector<std::uint32_t> seen;
  ClientRig rig(kDomainBase + 4, options("cb"), testConfig(), testEngine(),
                [&](const comp::CostMapReply& r) {
                  std::lock_guard lock(mutex);
                  seen.push_back(r.sequence_number);
                });
  ASSERT_TRUE(rig.matched());
  EXPECT_FALSE(rig.client.latest().has_value());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(rig.client.request(makeScene(i)).has_value());
  const auto latest = rig.client.latest();
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->sequence_number, 3u);
  EXPECT_EQ(rig.client.received(), 3u);
  std::lock_guard lock(mutex);
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{1, 2, 3}));
}

TEST(CostMapClient, OtherRobotsMapsOnlyWithAllRobots) {
  loadTestQos();
  auto node_participant = testParticipant(kDomainBase + 5);
  comp::Component node(*node_participant, testConfig(), testEngine(), testLogger());
  auto app = testParticipant(kDomainBase + 5);
  std::atomic<int> monitor_maps{0};
  comp::CostMapClientOptions mo = options("mon");
  mo.all_robots = true;
  comp::CostMapClient monitor(*app, mo, [&](const comp::CostMapReply&) { ++monitor_maps; });
  comp::CostMapClient own(*app, options("own"));
  comp::CostMapClient other(*app, options("other"));
  ASSERT_TRUE(monitor.waitForNode(10s) && own.waitForNode(10s) && other.waitForNode(10s));
  ASSERT_TRUE(waitUntil([&] { return node.status().matched_map_readers >= 3; }));
  ASSERT_TRUE(other.request(makeScene(1)).has_value());
  // publish(): as given, here for a robot id of the monitor's choosing.
  auto m = sceneMsg<comp::msg::KeyedScene_>(makeScene(2), "fleet7", 42);
  monitor.publish(m);
  const auto fleet = monitor.waitFor(42, 10s, "fleet7");
  ASSERT_TRUE(fleet.has_value());
  EXPECT_EQ(fleet->robot_id, "fleet7");
  EXPECT_TRUE(monitor.latest("other").has_value());
  EXPECT_TRUE(waitUntil([&] { return monitor_maps == 2; }));
  EXPECT_EQ(monitor.received(), 2u);
  // A client without all_robots keeps its own robot's maps only.
  EXPECT_EQ(own.received(), 0u);
  EXPECT_FALSE(own.latest("other").has_value());
  EXPECT_EQ(other.received(), 1u);
}

TEST(CostMapClient, ListenerOnlyHasNoSceneWriter) {
  ClientRig rig(kDomainBase + 8, options("talker"));
  ASSERT_TRUE(rig.matched());
  comp::CostMapClientOptions lo = options("talker");
  lo.scene_topic.clear();
  comp::CostMapClient listener(*rig.app_participant, lo);
  ASSERT_TRUE(listener.waitForNode(10s));
  ASSERT_TRUE(waitUntil([&] { return rig.node.status().matched_map_readers == 2; }));
  const auto reply = rig.client.request(makeScene());
  ASSERT_TRUE(reply.has_value());
  const auto heard = listener.waitFor(reply->sequence_number, 10s);
  ASSERT_TRUE(heard.has_value());
  EXPECT_EQ(heard->writer, reply->writer);  // the same node's writer
  EXPECT_FALSE(heard->writer.empty());
  EXPECT_EQ(rig.node.status().matched_scene_writers, 1u);  // the talker only
  EXPECT_THROW(listener.send(makeScene()), std::logic_error);
  EXPECT_THROW(listener.request(makeScene()), std::logic_error);
}

TEST(CostMapClient, MalformedMapsAreCountedNotHandedOut) {
  loadTestQos();
  auto app = testParticipant(kDomainBase + 6);
  comp::CostMapClient client(*app, options("bad"));
  TestWriter<comp::KeyedCostMapPubSubType> fake(*app, "sngnn2d/costmap", "sngnn2d_realtime");
  ASSERT_TRUE(fake.waitForMatch());
  comp::msg::KeyedCostMap_ m;
  m.robot_id("bad");
  m.sequence_number(1);
  m.info().width(3);
  m.info().height(3);
  m.cost(std::vector<float>(9, 0.5f));
  ASSERT_TRUE(fake.write(m));
  EXPECT_TRUE(waitUntil([&] { return client.malformed() == 1; }));
  EXPECT_EQ(client.received(), 0u);
  EXPECT_FALSE(client.waitFor(1, 100ms).has_value());
}

TEST(CostMapClient, BadOptionsThrowConfigError) {
  loadTestQos();
  auto participant = testParticipant(kDomainBase + 7);
  auto expectConfigError = [&](const comp::CostMapClientOptions& o, const std::string& names) {
    try {
      comp::CostMapClient client(*participant, o);
      ADD_FAILURE() << "accepted: " << names;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  auto with = [](auto change) {
    comp::CostMapClientOptions o;
    change(o);
    return o;
  };
  expectConfigError(with([](auto& o) { o.robot_id = ""; }), "robot_id");
  expectConfigError(with([](auto& o) { o.robot_id = "twelve_chars"; }), "twelve_chars");
  expectConfigError(with([](auto& o) { o.attempts = 0; }), "attempts = 0");
  expectConfigError(with([](auto& o) { o.reply_timeout_s = 0.0; }), "reply_timeout_s = 0");
  expectConfigError(
      with([](auto& o) { o.reply_timeout_s = std::numeric_limits<double>::quiet_NaN(); }),
      "reply_timeout_s = nan");
  expectConfigError(with([](auto& o) { o.max_robot_ids = 0; }), "max_robot_ids = 0");
  expectConfigError(with([](auto& o) { o.costmap_topic = ""; }), "costmap_topic");
  expectConfigError(with([](auto& o) { o.costmap_reader_profile = "sngnn2d_realtme"; }),
                    "sngnn2d_realtme");
  expectConfigError(with([](auto& o) { o.scene_writer_profile = "no_such_profile"; }),
                    "no_such_profile");
  // Nothing was left behind in the participant by the refused clients: a good one still works.
  EXPECT_NO_THROW(comp::CostMapClient(*participant, comp::CostMapClientOptions{}));
}

}  // namespace
}  // namespace sngnn2d::test
