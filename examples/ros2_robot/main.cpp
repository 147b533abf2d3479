// ros2_robot: plays a ROS 2 robot on the wire from the simulator, for
// `sngnn2d_node --ros2-namespace NS --ros2-inputs` (docs/ros2.md). It publishes only what a ROS 2
// robot publishes, with the ROS 2 wire names and QoS:
//   /map         nav_msgs/OccupancyGrid   the room, once (reliable, transient local)
//   /tf_static   tf2_msgs/TFMessage       map -> odom (identity), once (reliable, transient local)
//   /tf          tf2_msgs/TFMessage       odom -> base_link at 20 Hz (reliable, volatile)
//   NS/people    people_msgs/People       at --people-rate Hz, in map, with velocities and names
// The robot drives back and forth between its start and goal (A* on the room, path tracking);
// walking people follow the social force model, standing ones stand. README.md beside this file.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <thread>

#include "nav_msgsPubSubTypes.h"
#include "people_msgsPubSubTypes.h"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/planner.hpp"
#include "sngnn2d/sim/simulator.hpp"
#include "sngnn2d/sim/world.hpp"
#include "tf2_msgsPubSubTypes.h"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop = true;
}

namespace comp = sngnn2d::component;
namespace fdds = eprosima::fastdds::dds;
namespace sim = sngnn2d::sim;
namespace people_msg = ::people_msgs::msg::dds_;
namespace tf2_msg = ::tf2_msgs::msg::dds_;

builtin_interfaces::msg::dds_::Time_ stampOf(std::chrono::system_clock::time_point t) {
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
  builtin_interfaces::msg::dds_::Time_ s;
  s.sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  s.nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
  return s;
}

comp::geo::TransformStamped_ transform(const std::string& parent, const std::string& child,
                                       double x, double y, double yaw,
                                       const builtin_interfaces::msg::dds_::Time_& stamp) {
  comp::geo::TransformStamped_ t;
  t.header().frame_id(parent);
  t.header().stamp(stamp);
  t.child_frame_id(child);
  t.transform().translation().x(x);
  t.transform().translation().y(y);
  t.transform().rotation(comp::quaternionFromYaw(yaw));
  return t;
}

fdds::DataWriterQos writerQos(bool transient_local, std::int32_t depth) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind =
      transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  return q;
}

struct Writer {
  comp::TopicPtr topic;
  comp::WriterPtr writer;
};

template <typename PubSubType>
Writer makeWriter(fdds::DomainParticipant& p, fdds::Publisher& pub, const std::string& topic,
                  const fdds::DataWriterQos& qos) {
  comp::registerType(p, fdds::TypeSupport(new PubSubType()));
  Writer w;
  w.topic = comp::makeTopic(p, topic, PubSubType().getName());
  w.writer = comp::makeWriter(pub, *w.topic, qos);
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ros2_robot: plays a ROS 2 robot from the simulator on the wire (map, TF, "
      "people_msgs/People) "
      "for sngnn2d_node --ros2-inputs"};
  app.footer("Exit codes: 0 after --duration or on Ctrl-C, 2 bad arguments, 4 DDS failure.");
  int domain = 0;
  std::string ns = "robot1", scenario = "C", qos_file, profile = "sngnn2d_participant";
  std::uint64_t seed = 1;
  double duration_s = 0.0, people_rate = 10.0;
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--namespace", ns, "The robot's ROS 2 namespace (people on NS/people)");
  app.add_option("--scenario", scenario,
                 "Simulator scenario: A, B or C (people standing, walking)");
  app.add_option("--seed", seed, "World seed");
  app.add_option("--people-rate", people_rate, "People messages per second")
      ->check(CLI::Range(0.5, 100.0));
  app.add_option("--duration", duration_s, "Stop after this many seconds (0: until Ctrl-C)");
  app.add_option("--qos", qos_file, "Fast DDS XML profiles (default: the shipped file)");
  app.add_option("--profile", profile, "Participant profile");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? sngnn2d::kExitOk : sngnn2d::kExitUsage;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  try {
    const sim::World world = sim::generateWorld(seed, sim::scenarioSpec(scenario));
    sim::Simulator simulator(world);
    // The robot's path, start -> goal, replanned the other way at each end.
    const auto geometry = sim::plannerGeometry(world.room, 0.1);
    const auto traversal = sim::staticTraversal(world.room, world.objects, geometry, 0.4);
    sim::AStarOptions astar;
    astar.resolution = 0.1;
    sngnn2d::Point2 target = world.robot_goal;
    auto path = sim::planPath(traversal, geometry, simulator.robot().position, target, astar);
    if (!path) throw std::runtime_error("ros2_robot: no path from the robot's start to its goal");

    comp::loadQosFile(qos_file.empty() ? comp::shippedQosFile() : std::filesystem::path(qos_file));
    comp::ParticipantPtr participant = comp::makeParticipant(domain, profile);
    comp::PublisherPtr publisher = comp::makePublisher(*participant);
    Writer map = makeWriter<comp::nav::OccupancyGrid_PubSubType>(*participant, *publisher, "rt/map",
                                                                 writerQos(true, 1));
    Writer tf_static = makeWriter<tf2_msg::TFMessage_PubSubType>(
        *participant, *publisher, "rt/tf_static", writerQos(true, 1));
    Writer tf = makeWriter<tf2_msg::TFMessage_PubSubType>(*participant, *publisher, "rt/tf",
                                                          writerQos(false, 100));
    Writer people = makeWriter<people_msg::People_PubSubType>(
        *participant, *publisher, comp::resolveRos2Topic(ns, "people"), writerQos(false, 10));

    const sngnn2d::adapters::OccupancyGrid grid = sim::roomOccupancyGrid(world.room);
    comp::nav::OccupancyGrid_ m;
    m.header().frame_id(grid.frame_id);
    m.header().stamp(stampOf(std::chrono::system_clock::now()));
    m.info().resolution(static_cast<float>(grid.resolution));
    m.info().width(grid.width);
    m.info().height(grid.height);
    m.info().origin().position().x(grid.origin.x);
    m.info().origin().position().y(grid.origin.y);
    m.info().origin().orientation(comp::quaternionFromYaw(0.0));
    m.data(grid.data);
    map.writer->write(&m);
    tf2_msg::TFMessage_ statics;
    statics.transforms().push_back(
        transform("map", "odom", 0.0, 0.0, 0.0, stampOf(std::chrono::system_clock::now())));
    tf_static.writer->write(&statics);
    std::cout << "ros2_robot: scenario " << scenario << " seed " << seed << ", room of "
              << world.room.size() << " corners, " << world.humans.size() << " people, on domain "
              << domain << " (people on '" << comp::resolveRos2Topic(ns, "people") << "')"
              << std::endl;

    const double dt = simulator.options().dt_s;
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    int step = 0,
        people_every = std::max(1, static_cast<int>(std::lround(1.0 / (people_rate * dt))));
    while (!g_stop) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (duration_s > 0 && elapsed >= duration_s) break;
      if ((simulator.robot().position - target).norm() < 0.3) {
        target = (target - world.robot_goal).norm() < 1e-9 ? world.robot_start : world.robot_goal;
        if (auto p =
                sim::planPath(traversal, geometry, simulator.robot().position, target, astar)) {
          path = std::move(p);
        }
      }
      simulator.step(sim::trackPath(simulator.robot(), *path, simulator.options().robot, {}));
      const auto stamp = stampOf(std::chrono::system_clock::now());
      tf2_msg::TFMessage_ d;
      const auto& r = simulator.robot();
      d.transforms().push_back(
          transform("odom", "base_link", r.position.x(), r.position.y(), r.yaw, stamp));
      tf.writer->write(&d);
      if (step % people_every == 0) {
        people_msg::People_ p;
        p.header().frame_id("map");
        p.header().stamp(stamp);
        for (const auto& h : simulator.humans()) {
          people_msg::Person_ person;
          person.name("person" + std::to_string(h.id));
          person.position().x(h.position.x());
          person.position().y(h.position.y());
          person.velocity().x(h.velocity.x());
          person.velocity().y(h.velocity.y());
          person.reliability(1.0);
          p.people().push_back(person);
        }
        people.writer->write(&p);
      }
      if (step % static_cast<int>(std::lround(1.0 / dt)) == 0) {
        std::cout << "ros2_robot: t = " << simulator.time() << " s, robot at (" << r.position.x()
                  << ", " << r.position.y() << ") heading " << r.yaw << std::endl;
      }
      ++step;
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(dt));
      std::this_thread::sleep_until(next);
    }
    std::cout << "ros2_robot: stopped after " << simulator.time() << " s" << std::endl;
  } catch (const sngnn2d::ConfigError& e) {
    std::cerr << "ros2_robot: " << e.what() << '\n';
    return sngnn2d::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "ros2_robot: " << e.what() << '\n';
    return sngnn2d::kExitRuntimeError;
  }
  return sngnn2d::kExitOk;
}
