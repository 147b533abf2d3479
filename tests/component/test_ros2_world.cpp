// A simulated world published as a ROS 2 robot would publish it (docs/ros2.md): the room as an
// OccupancyGrid on /map, the robot's pose as TF (map -> odom -> base_link), the people as
// people_msgs/People (positions, velocities and names; no headings, no interactions). The node's
// map from the assembled scene is compared with the shipped model's map of the true scene (true
// room polygon, true headings and interactions, sim::sceneInRobotFrame): the mean absolute
// difference says what the ROS 2 inputs cost (wall approximation, guessed headings, detected or
// missing interactions). Figures in docs/ros2.md.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "dds_test_util.hpp"
#include "people_msgsPubSubTypes.h"
#include "process_util.hpp"
#include "ros2_test_util.hpp"
#include "sngnn2d/sim/world.hpp"
#include "tf2_msgsPubSubTypes.h"

namespace sngnn2d::test {
namespace {

constexpr int kDomain = 112;

namespace people_msg = ::people_msgs::msg::dds_;
namespace tf2_msg = ::tf2_msgs::msg::dds_;

std::shared_ptr<const Engine> shippedEngine() {
  static const auto engine = std::make_shared<const Engine>(
      loadModel(std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn2d.model"));
  return engine;
}

// The room's static map (sim::roomOccupancyGrid) as an OccupancyGrid_ message.
comp::nav::OccupancyGrid_ roomGrid(const std::vector<Point2>& room) {
  const adapters::OccupancyGrid g = sim::roomOccupancyGrid(room);
  comp::nav::OccupancyGrid_ m;
  m.header().frame_id(g.frame_id);
  m.info().resolution(static_cast<float>(g.resolution));
  m.info().width(g.width);
  m.info().height(g.height);
  m.info().origin().position().x(g.origin.x);
  m.info().origin().position().y(g.origin.y);
  m.info().origin().orientation(comp::quaternionFromYaw(g.origin.yaw));
  m.data(g.data);
  return m;
}

TEST(Ros2World, SimulatedWorldsThroughPeopleTfAndMapAgainstTheTrueScene) {
  loadTestQos();
  comp::ComponentConfig config = testConfig();
  config.native_input = false;
  config.ros2_namespaces = {"robot1"};
  config.outputs.ros2_costmap_raw = true;
  config.ros2_inputs.enabled = true;
  const auto worlds = {"A", "B", "C"};
  for (const std::string interactions : {"none", "detect"}) {
    config.ros2_inputs.interactions = interactions;
    double sum_mad = 0.0;
    int count = 0;
    for (const char* scenario : worlds) {
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        const sim::World world = sim::generateWorld(seed, sim::scenarioSpec(scenario));
        // A node and a robot on a fresh domain entity set per world: no state carries over.
        auto node_participant = testParticipant(kDomain);
        comp::Component node(*node_participant, config, shippedEngine(), testLogger());
        auto app = testParticipant(kDomain);
        TestReader<comp::msg::CostMap_PubSubType> maps(*app, "rt/robot1/costmap_raw",
                                                       "sngnn2d_ros2_default");
        TestWriter<tf2_msg::TFMessage_PubSubType> tf(*app, "rt/tf", "sngnn2d_ros2_default");
        TestWriter<tf2_msg::TFMessage_PubSubType> tf_static(*app, "rt/tf_static",
                                                            "sngnn2d_ros2_transient_local");
        TestWriter<people_msg::People_PubSubType> people(*app, "rt/robot1/people",
                                                         "sngnn2d_ros2_default");
        TestWriter<comp::nav::OccupancyGrid_PubSubType> map(*app, "rt/map",
                                                            "sngnn2d_ros2_transient_local");
        ASSERT_TRUE(tf.waitForMatch() && tf_static.waitForMatch() && people.waitForMatch() &&
                    map.waitForMatch() && maps.waitForMatch());
        auto grid = roomGrid(world.room);
        ASSERT_TRUE(map.write(grid));
        const std::int64_t t0 = nowNs();
        // map -> odom identity; odom -> base_link the robot's start pose, held for 2 s.
        tf2_msg::TFMessage_ s;
        s.transforms().push_back(transform("map", "odom", {0.0, 0.0, 0.0}, t0));
        ASSERT_TRUE(tf_static.write(s));
        tf2_msg::TFMessage_ d;
        for (int k = -10; k <= 10; ++k) {
          d.transforms().push_back(
              transform("odom", "base_link",
                        {world.robot_start.x(), world.robot_start.y(), world.robot_start_yaw},
                        t0 + k * 100'000'000LL));
        }
        ASSERT_TRUE(tf.write(d));
        people_msg::People_ m;
        m.header().frame_id("map");
        m.header().stamp(timeOf(t0));
        for (const auto& h : world.humans) {
          people_msg::Person_ p;
          p.name("person" + std::to_string(h.id));
          p.position().x(h.position.x());
          p.position().y(h.position.y());
          p.velocity().x(h.velocity.x());
          p.velocity().y(h.velocity.y());
          p.reliability(1.0);
          m.people().push_back(p);
        }
        // Wait for a map made with the walls (the static map may come after the first people).
        const bool got = waitUntil([&] {
          people.write(m);
          return maps.waitFor([](const auto&) { return true; }, 200ms).has_value() &&
                 node.status().assembled_scenes >= 3;
        });
        ASSERT_TRUE(got) << scenario << seed << ": no map (tf_failures "
                         << node.status().tf_failures << ", input_errors "
                         << node.status().input_errors << ")";
        const MapF assembled = comp::costFromMsg(maps.samples().back());
        Scene truth = sim::sceneInRobotFrame(world.room, world.humans, {}, world.interactions,
                                             world.robot_start, world.robot_start_yaw);
        // Interactions with objects need the objects: this world publishes none, so the true
        // scene keeps only the human-human ones.
        std::erase_if(truth.interactions, [&](const Interaction& i) {
          const auto human = [&](EntityId id) {
            return std::any_of(truth.humans.begin(), truth.humans.end(),
                               [&](const Human& h) { return h.id == id; });
          };
          return !human(i.a) || !human(i.b);
        });
        const MapF acceptability = shippedEngine()->infer(truth);
        const MapF cost = (1.0f - acceptability.array()).matrix();
        sum_mad += (assembled - cost).cwiseAbs().mean();
        ++count;
      }
    }
    std::cout << "interactions " << interactions << ": mean absolute cost difference, assembled "
              << "against true scene, over " << count
              << " worlds (S_A, S_B, S_C x 4): " << sum_mad / count << "\n";
    EXPECT_LT(sum_mad / count, 0.1) << interactions;
  }
}

#ifdef SNGNN2D_ROS2_ROBOT_EXE
// examples/ros2_robot, a process playing a ROS 2 robot from the simulator, drives the node's ROS 2
// inputs: scenes are assembled at the people rate and answered, walls come from its map.
TEST(Ros2World, Ros2RobotExampleDrivesTheNode) {
  loadTestQos();
  const int domain = kDomain + 1;
  comp::ComponentConfig config = testConfig();
  config.native_input = false;
  config.ros2_namespaces = {"robot1"};
  config.ros2_inputs.enabled = true;
  auto node_participant = testParticipant(domain);
  comp::Component node(*node_participant, config, shippedEngine(), testLogger());
  Process robot({"--domain", std::to_string(domain), "--profile", kTestParticipantProfile,
                 "--duration", "20", "--scenario", "C"},
                SNGNN2D_ROS2_ROBOT_EXE);
  ASSERT_TRUE(waitUntil([&] { return node.status().published >= 20; }, 20s))
      << "assembled " << node.status().assembled_scenes << ", tf_failures "
      << node.status().tf_failures << "\n"
      << robot.output();
  const auto s = node.status();
  std::cout << "ros2_robot -> node: " << s.assembled_scenes << " scenes assembled, " << s.published
            << " published, " << s.tf_failures << " TF failures, heading guesses "
            << s.heading_from_velocity << " velocity / " << s.heading_from_memory << " memory / "
            << s.heading_from_group << " group / " << s.heading_facing_robot << " robot\n";
  EXPECT_EQ(s.rejected_invalid, 0u);
  EXPECT_EQ(s.input_errors, 0u);
  EXPECT_GT(s.heading_from_velocity, 0u) << "scenario C has walking people";
  robot.signal(SIGTERM);
  EXPECT_EQ(robot.wait(), 0) << robot.output();
}
#endif

}  // namespace
}  // namespace sngnn2d::test
