// scene_player: publishes scenes at a set rate for one or several robots, from a SocNav1 JSON
// lines file (the engine's reader: the same conversion as everywhere else) or from the scenario
// generator. README.md beside this file.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <thread>

#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#ifdef SNGNN2D_HAVE_TRAINING
#include "sngnn2d/training/generator.hpp"
#endif

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop = true;
}

namespace comp = sngnn2d::component;
namespace fdds = eprosima::fastdds::dds;

// One writer: keyed on the native topic, or keyless on rt/<ns>/scene.
struct Output {
  std::string label;
  std::string robot_id;  // empty on ROS 2 topics: the namespace is the robot
  comp::TopicPtr topic;
  comp::WriterPtr writer;
  bool keyed = true;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "scene_player: publishes SocNav1 scenes (or generated ones) as sngnn2d Scene "
      "samples at a set rate"};
  app.footer(
      "Exit codes: 0 after the last scene or on Ctrl-C, 2 bad arguments or no scenes, 4 DDS "
      "failure.");
  std::string scenes_file, qos_file, profile = "sngnn2d_participant",
                                     writer_profile = "sngnn2d_realtime";
  int domain = 0;
  double rate = 10.0, wait_s = 5.0;
  std::size_t count = 0;
  std::vector<std::string> robot_ids, namespaces;
  std::uint64_t generate_seed = 0;
  auto* o_scenes = app.add_option("--scenes", scenes_file, "SocNav1 JSON lines file");
#ifdef SNGNN2D_HAVE_TRAINING
  auto* o_gen = app.add_option("--generate", generate_seed,
                               "Generate scenes with this seed instead of reading a file");
  o_scenes->excludes(o_gen);
#else
  (void)generate_seed;
  (void)o_scenes;
#endif
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--rate", rate, "Scenes per second per robot [Hz]")
      ->check(CLI::Range(0.01, 10000.0));
  app.add_option("--count", count, "Scenes per robot (default: every scene of the file once)");
  app.add_option("--robot-id", robot_ids, "Robot id(s) on the native topic (default robot1)");
  int robots = 0;
  auto* o_robots = app.add_option("--robots", robots,
                                  "Publish for N robots robot0..robot<N-1> on the native topic "
                                  "(a fleet; instead of --robot-id)")
                       ->check(CLI::Range(1, 100000));
  app.add_option("--ros2-namespace", namespaces, "Publish on rt/NS/scene instead (repeatable)");
  app.add_option("--qos", qos_file, "Fast DDS XML profiles (default: the shipped file)");
  app.add_option("--profile", profile, "Participant profile");
  app.add_option("--writer-profile", writer_profile, "DataWriter profile");
  app.add_option("--wait", wait_s, "Wait this long for a reader before publishing [s]");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? sngnn2d::kExitOk : sngnn2d::kExitUsage;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  // Scenes, robot frame.
  std::vector<sngnn2d::Scene> scenes;
  try {
    if (!scenes_file.empty()) {
      for (auto& record : sngnn2d::readSocNav1File(scenes_file)) {
        if (record.scene) {
          scenes.push_back(std::move(*record.scene));
        } else {
          std::cerr << "scene_player: " << scenes_file << ":" << record.line_number
                    << ": skipped: " << record.error << '\n';
        }
      }
    }
#ifdef SNGNN2D_HAVE_TRAINING
    else if (o_gen->count()) {
      scenes = sngnn2d::training::generateScenes(generate_seed, 0, count == 0 ? 100 : count);
    }
#endif
  } catch (const std::exception& e) {
    std::cerr << "scene_player: " << e.what() << '\n';
    return sngnn2d::kExitUsage;
  }
  if (scenes.empty()) {
    std::cerr << "scene_player: no scenes (give --scenes FILE.jsonl"
#ifdef SNGNN2D_HAVE_TRAINING
              << " or --generate SEED"
#endif
              << ")\n";
    return sngnn2d::kExitUsage;
  }
  if (count == 0) count = scenes.size();
  if (o_robots->count()) {
    if (!robot_ids.empty()) {
      std::cerr << "scene_player: --robots and --robot-id exclude each other\n";
      return sngnn2d::kExitUsage;
    }
    for (int i = 0; i < robots; ++i) robot_ids.push_back("robot" + std::to_string(i));
  }
  if (robot_ids.empty() && namespaces.empty()) robot_ids = {"robot1"};
  for (const auto& id : robot_ids) {
    if (id.empty() || id.size() > comp::kMaxRobotIdLength) {
      std::cerr << "scene_player: --robot-id '" << id << "' must have 1.."
                << comp::kMaxRobotIdLength << " characters\n";
      return sngnn2d::kExitUsage;
    }
  }

  try {
    if (qos_file.empty()) qos_file = comp::shippedQosFile().string();
    comp::loadQosFile(qos_file);
    comp::ParticipantPtr participant = comp::makeParticipant(domain, profile);
    comp::PublisherPtr publisher = comp::makePublisher(*participant);
    fdds::DataWriterQos qos;
    if (publisher->get_datawriter_qos_from_profile(writer_profile, qos) !=
        ReturnCode_t::RETCODE_OK) {
      std::cerr << "scene_player: data_writer profile '" << writer_profile << "' is not in "
                << qos_file << '\n';
      return sngnn2d::kExitUsage;
    }
    std::vector<Output> outputs;
    if (robot_ids.size() > 64) {  // the shipped profiles hold 64 instances (robot ids)
      auto& limits = qos.resource_limits();
      limits.max_instances = static_cast<std::int32_t>(robot_ids.size());
      limits.max_samples =
          limits.max_instances * std::max<std::int32_t>(1, limits.max_samples_per_instance);
    }
    if (!robot_ids.empty()) {
      comp::registerType(*participant, fdds::TypeSupport(new comp::KeyedScenePubSubType()));
      auto topic = comp::makeTopic(*participant, "sngnn2d/scene", comp::kKeyedSceneTypeName);
      auto writer = comp::makeWriter(*publisher, *topic, qos);
      for (const auto& id : robot_ids) {
        outputs.push_back({"robot " + id, id, nullptr, nullptr, true});
      }
      outputs.front().topic = std::move(topic);  // one writer serves every robot id (keyed)
      outputs.front().writer = std::move(writer);
    }
    if (!namespaces.empty()) {
      comp::registerType(*participant, fdds::TypeSupport(new comp::msg::Scene_PubSubType()));
      for (const auto& ns : namespaces) {
        const std::string name = comp::ros2TopicName(ns, "scene");
        auto topic = comp::makeTopic(*participant, name, comp::kSceneTypeName);
        auto writer = comp::makeWriter(*publisher, *topic, qos);
        outputs.push_back({name, "", std::move(topic), std::move(writer), false});
      }
    }
    // Wait (bounded) until every writer has a reader, so the first scenes are not lost.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
    for (auto& o : outputs) {
      if (!o.writer) continue;
      fdds::PublicationMatchedStatus st;
      while (!g_stop && std::chrono::steady_clock::now() < deadline &&
             (o.writer->get_publication_matched_status(st), st.current_count == 0)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (st.current_count == 0) std::cerr << "scene_player: no reader yet for " << o.label << '\n';
    }

    const auto period = std::chrono::duration<double>(1.0 / rate);
    auto next = std::chrono::steady_clock::now();
    comp::msg::KeyedScene_ keyed;
    comp::msg::Scene_ keyless;
    fdds::DataWriter* native_writer = outputs.empty() ? nullptr : outputs.front().writer.get();
    std::size_t sent = 0;
    for (std::size_t i = 0; i < count && !g_stop; ++i) {
      const sngnn2d::Scene& scene = scenes[i % scenes.size()];
      const auto stamp = comp::stampNow();
      auto fill = [&](auto& m, const std::string& robot_id) {
        comp::sceneToMsg(scene, m);
        m.header().stamp(stamp);
        m.header().frame_id("base_link");  // robot-frame scenes: identity pose
        m.robot_id(robot_id);
        m.sequence_number(static_cast<std::uint32_t>(i + 1));
      };
      for (auto& o : outputs) {
        if (o.keyed) {
          fill(keyed, o.robot_id);
          native_writer->write(&keyed);
        } else {
          fill(keyless, o.robot_id);
          o.writer->write(&keyless);
        }
        ++sent;
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
    std::cout << "scene_player: published " << sent << " scene(s) for " << outputs.size()
              << " robot(s)" << std::endl;
    // Writers and topics are deleted before the publisher and the participant (declaration order).
    for (auto& o : outputs) o.writer.reset();
  } catch (const std::exception& e) {
    std::cerr << "scene_player: " << e.what() << '\n';
    return sngnn2d::kExitRuntimeError;
  }
  return sngnn2d::kExitOk;
}
