// costmap_viewer: subscribes to sngnn2d maps and writes each as a PNG heat map (and a .npy with
// --npy), or shows it in a window with --show when a display exists. README.md beside this file.
#include <CLI/CLI.hpp>
#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "sngnn2d/adapters/grid.hpp"
#include "sngnn2d/adapters/image_files.hpp"
#include "sngnn2d/adapters/render.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/costmap_client.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#ifdef SNGNN2D_HAVE_HIGHGUI
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#endif

namespace {

namespace comp = sngnn2d::component;
namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop = true;
}

// A received map: cost in engine cell order, and a name for its files.
struct Received {
  std::string name;
  sngnn2d::MapF cost;
  std::string timing;  ///< where the map's latency went, when the message says (native topic)
};

// Hands maps from the DDS listener to the main thread (files are written there, not in the
// listener).
class Inbox {
 public:
  void push(Received r) {
    {
      std::lock_guard lock(mutex_);
      items_.push_back(std::move(r));
    }
    cv_.notify_one();
  }
  std::optional<Received> pop(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [&] { return !items_.empty(); })) return std::nullopt;
    Received r = std::move(items_.front());
    items_.pop_front();
    return r;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Received> items_;
};

// Native KeyedCostMap_ through a listen-only CostMapClient for every robot: costs as published,
// with the node's timing fields. Runs in the DDS listener thread: only formats and queues.
void pushNative(Inbox& inbox, const comp::CostMapReply& reply) {
  // The node's own figures, and the scene's age on arrival here (publisher and viewer on one
  // host share the clock).
  std::ostringstream timing;
  timing.precision(3);
  timing << std::fixed << "graph " << reply.message->timing().graph_us() / 1000.0
         << " ms, inference " << reply.message->timing().inference_us() / 1000.0
         << " ms, scene to map arrival "
         << (reply.latency_us >= 0.0 ? reply.latency_us / 1000.0 : -1.0) << " ms";
  inbox.push(
      {reply.robot_id + "_" + std::to_string(reply.sequence_number), reply.cost, timing.str()});
}

// ROS 2 OccupancyGrid_: values 0..100 back to cost in [0, 1] (-1 unknown shown as 1), and from
// the grid order back to the engine's image order (the adapters' inverse reordering).
class GridListener : public fdds::DataReaderListener {
 public:
  GridListener(Inbox& inbox, std::string ns) : inbox_(inbox), ns_(std::move(ns)) {}
  void on_data_available(fdds::DataReader* reader) override {
    try {
      comp::nav::OccupancyGrid_ g;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&g, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        sngnn2d::adapters::CostGrid grid;
        grid.geometry = sngnn2d::adapters::robotFrameGeometry();
        if (g.info().width() != static_cast<std::uint32_t>(grid.geometry.width) ||
            g.info().height() != static_cast<std::uint32_t>(grid.geometry.height) ||
            g.data().size() != static_cast<std::size_t>(grid.geometry.cells())) {
          std::cerr << "costmap_viewer: grid of " << g.info().width() << " x " << g.info().height()
                    << " is not an sngnn2d map, skipped\n";
          continue;
        }
        grid.cost.resize(grid.geometry.height, grid.geometry.width);
        for (std::size_t k = 0; k < g.data().size(); ++k) {
          const int v = g.data()[k];
          grid.cost.data()[k] = v < 0 ? 1.0f : static_cast<float>(v) / 100.0f;
        }
        inbox_.push({ns_ + "_" + std::to_string(++count_),
                     sngnn2d::adapters::imageOrderFromRobotFrameGrid(grid),
                     "OccupancyGrid: no timing fields"});
      }
    } catch (const std::exception& e) {
      std::cerr << "costmap_viewer: sample dropped: " << e.what() << '\n';
    }
  }

 private:
  Inbox& inbox_;
  std::string ns_;
  std::size_t count_ = 0;
};

std::string safeName(std::string s) {
  for (char& c : s) {
    if (c == '/') c = '_';
  }
  return s;
}

// The participant part (the first 12 of the 16 bytes) of an instance handle as operator<< prints
// it ("a.b.c. ... .p"): a node's map writers and its Status writer share it.
std::string participantOf(const std::string& handle) {
  std::size_t pos = 0;
  for (int i = 0; i < 12 && pos != std::string::npos; ++i) pos = handle.find('.', pos + 1);
  return pos == std::string::npos ? handle : handle.substr(0, pos);
}

// --fleet-report: which node served each robot, gaps, owner changes and duplicates (docs/fleet.md).
class FleetReport : public fdds::DataReaderListener {
 public:
  void onMap(const comp::CostMapReply& r) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    Robot& robot = robots_[r.robot_id];
    if (robot.maps > 0) {
      robot.longest_gap_s =
          std::max(robot.longest_gap_s, std::chrono::duration<double>(now - robot.last).count());
      if (r.writer != robot.writer) ++robot.owner_changes;
      if (r.sequence_number == robot.sequence) ++robot.duplicates;
    }
    ++robot.maps;
    robot.last = now;
    robot.writer = r.writer;
    robot.sequence = r.sequence_number;
    ++robot.by_writer[r.writer];
  }
  // Status samples name the node of their participant.
  void on_data_available(fdds::DataReader* reader) override {
    comp::msg::Status_ m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::ostringstream h;
      h << info.publication_handle;
      std::lock_guard lock(mutex_);
      nodes_[participantOf(h.str())] = m.node_name();
    }
  }
  void print(std::ostream& out) {
    std::lock_guard lock(mutex_);
    std::map<std::string, int> primaries;
    out << "robot        maps  node (maps)                    longest gap [s]  owner changes  "
           "duplicates\n";
    for (const auto& [id, r] : robots_) {
      std::string served;
      for (const auto& [writer, n] : r.by_writer) {
        served += (served.empty() ? "" : ", ") + nodeOf(writer) + " (" + std::to_string(n) + ")";
      }
      ++primaries[nodeOf(r.writer)];
      char line[256];
      std::snprintf(line, sizeof line, "%-11s %5zu  %-30s %15.3f  %13d  %10d\n", id.c_str(), r.maps,
                    served.c_str(), r.longest_gap_s, r.owner_changes, r.duplicates);
      out << line;
    }
    out << "robots per node (last map):";
    for (const auto& [node, n] : primaries) out << " " << node << " " << n;
    out << "\n";
  }

 private:
  struct Robot {
    std::size_t maps = 0;
    std::chrono::steady_clock::time_point last;
    std::string writer;
    std::uint32_t sequence = 0;
    double longest_gap_s = 0;
    int owner_changes = 0;
    int duplicates = 0;
    std::map<std::string, std::size_t> by_writer;
  };
  std::string nodeOf(const std::string& writer) const {
    auto it = nodes_.find(participantOf(writer));
    return it != nodes_.end() ? it->second : "writer " + writer;
  }
  std::mutex mutex_;
  std::map<std::string, Robot> robots_;
  std::map<std::string, std::string> nodes_;  // participant -> node name
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"costmap_viewer: writes sngnn2d cost maps as PNG heat maps"};
  app.footer("Exit codes: 0 on a clean stop, 2 bad arguments, 4 DDS failure.");
  std::string out_dir, ns, qos_file, profile = "sngnn2d_participant",
                                     reader_profile = "sngnn2d_realtime";
  int domain = 0;
  std::size_t count = 0;
  bool npy = false, show = false;
  auto* o_out = app.add_option("--out", out_dir, "Folder for the images (created if needed)");
  double fleet_report_s = 0;
  app.add_option("--fleet-report", fleet_report_s,
                 "Listen this long [s] on the native topic, then print per robot which node served "
                 "it, gaps, owner changes and duplicates (no images; docs/fleet.md)")
      ->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--ros2-namespace", ns,
                 "Read nav_msgs/OccupancyGrid on rt/NS/costmap instead of the native topic");
  app.add_option("--count", count, "Stop after this many maps (0: until Ctrl-C)");
  app.add_flag("--npy", npy, "Also write each map's cost as .npy");
  app.add_flag("--show", show, "Show each map in a window (needs a display)");
  app.add_option("--qos", qos_file, "Fast DDS XML profiles (default: the shipped file)");
  app.add_option("--profile", profile, "Participant profile");
  app.add_option("--reader-profile", reader_profile,
                 "DataReader profile (default sngnn2d_realtime; sngnn2d_ros2_default with "
                 "--ros2-namespace)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? sngnn2d::kExitOk : sngnn2d::kExitUsage;
  }
  if (fleet_report_s <= 0 && o_out->count() == 0) {
    std::cerr << "costmap_viewer: --out is required (except with --fleet-report)\n";
    return sngnn2d::kExitUsage;
  }
  if (!ns.empty() && app.count("--reader-profile") == 0) reader_profile = "sngnn2d_ros2_default";
  if (fleet_report_s > 0 && app.count("--reader-profile") == 0) {
    reader_profile = "sngnn2d_realtime_fleet";
  }
  if (show) {
#ifdef SNGNN2D_HAVE_HIGHGUI
    if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
      std::cerr << "costmap_viewer: no display, writing files only\n";
      show = false;
    }
#else
    std::cerr << "costmap_viewer: built without OpenCV highgui, writing files only\n";
    show = false;
#endif
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);

  if (fleet_report_s > 0) {
    try {
      if (qos_file.empty()) qos_file = comp::shippedQosFile().string();
      comp::loadQosFile(qos_file);
      comp::ParticipantPtr participant = comp::makeParticipant(domain, profile);
      FleetReport report;
      comp::registerType(*participant, fdds::TypeSupport(new comp::msg::Status_PubSubType()));
      comp::SubscriberPtr subscriber = comp::makeSubscriber(*participant);
      comp::TopicPtr topic = comp::makeTopic(*participant, "sngnn2d/status", comp::kStatusTypeName);
      fdds::DataReaderQos sq;
      subscriber->get_datareader_qos_from_profile("sngnn2d_reliable", sq);
      comp::ReaderPtr status = comp::makeReader(*subscriber, *topic, sq, &report);
      comp::CostMapClientOptions options;
      options.scene_topic.clear();
      options.all_robots = true;
      options.costmap_reader_profile = reader_profile;
      auto maps = std::make_unique<comp::CostMapClient>(
          *participant, options, [&report](const comp::CostMapReply& r) { report.onMap(r); });
      std::cout << "costmap_viewer: fleet report over " << fleet_report_s << " s" << std::endl;
      const auto end =
          std::chrono::steady_clock::now() + std::chrono::duration<double>(fleet_report_s);
      while (!g_stop && std::chrono::steady_clock::now() < end) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      maps.reset();  // no listener call after this point
      status.reset();
      report.print(std::cout);
    } catch (const sngnn2d::ConfigError& e) {
      std::cerr << "costmap_viewer: " << e.what() << '\n';
      return sngnn2d::kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "costmap_viewer: " << e.what() << '\n';
      return sngnn2d::kExitRuntimeError;
    }
    return sngnn2d::kExitOk;
  }

  try {
    fs::create_directories(out_dir);
    if (qos_file.empty()) qos_file = comp::shippedQosFile().string();
    comp::loadQosFile(qos_file);
    Inbox inbox;
    GridListener grids(inbox, safeName(comp::normaliseNamespace(ns)));
    comp::ParticipantPtr participant = comp::makeParticipant(domain, profile);
    comp::SubscriberPtr subscriber;
    comp::TopicPtr topic;
    comp::ReaderPtr reader;
    std::unique_ptr<comp::CostMapClient> native;
    std::string listening;
    if (ns.empty()) {
      // Every robot's maps, no scene writer: the viewer is not a scene publisher.
      comp::CostMapClientOptions options;
      options.scene_topic.clear();
      options.all_robots = true;
      options.costmap_reader_profile = reader_profile;
      try {
        native = std::make_unique<comp::CostMapClient>(
            *participant, options,
            [&inbox](const comp::CostMapReply& reply) { pushNative(inbox, reply); });
      } catch (const sngnn2d::ConfigError& e) {
        std::cerr << "costmap_viewer: " << e.what() << '\n';
        return sngnn2d::kExitUsage;
      }
      listening = options.costmap_topic;
    } else {
      subscriber = comp::makeSubscriber(*participant);
      fdds::DataReaderQos qos;
      if (subscriber->get_datareader_qos_from_profile(reader_profile, qos) !=
          ReturnCode_t::RETCODE_OK) {
        std::cerr << "costmap_viewer: data_reader profile '" << reader_profile << "' is not in "
                  << qos_file << '\n';
        return sngnn2d::kExitUsage;
      }
      comp::registerType(*participant,
                         fdds::TypeSupport(new comp::nav::OccupancyGrid_PubSubType()));
      topic = comp::makeTopic(*participant, comp::ros2TopicName(ns, "costmap"),
                              comp::kOccupancyGridTypeName);
      reader = comp::makeReader(*subscriber, *topic, qos, &grids);
      listening = topic->get_name();
    }
    std::cout << "costmap_viewer: listening on " << listening << ", writing to " << out_dir
              << std::endl;
    std::size_t written = 0;
    while (!g_stop && (count == 0 || written < count)) {
      auto item = inbox.pop(std::chrono::milliseconds(200));
      if (!item) continue;
      const fs::path png = fs::path(out_dir) / (safeName(item->name) + ".png");
      sngnn2d::adapters::writeHeatmapPng(item->cost, sngnn2d::adapters::ValueKind::Cost, png);
      if (npy) {
        sngnn2d::adapters::writeNpy(item->cost,
                                    fs::path(out_dir) / (safeName(item->name) + ".npy"));
      }
      ++written;
      std::cout << png.string() << (item->timing.empty() ? "" : "  (" + item->timing + ")")
                << std::endl;
#ifdef SNGNN2D_HAVE_HIGHGUI
      if (show) {
        cv::imshow("sngnn2d cost", cv::imread(png.string()));
        cv::waitKey(1);
      }
#endif
    }
    reader.reset();  // no listener call after this point
    native.reset();
    std::cout << "costmap_viewer: wrote " << written << " map(s)" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "costmap_viewer: " << e.what() << '\n';
    return sngnn2d::kExitRuntimeError;
  }
  return sngnn2d::kExitOk;
}
