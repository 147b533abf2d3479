// soak_node: sngnn2d_node under a steady load for a long time, as a robot fleet would run it.
// README.md beside this file explains every flag and every figure of the report.
//
// It starts a real sngnn2d_node child process, publishes KeyedScene_ samples for N robots at R Hz
// each for D seconds from its own participant, a fraction F of them invalid (of several kinds,
// soak_scenes.hpp), reads every KeyedCostMap_ and the node's Status_, samples the node's memory
// once a second, stops the node with SIGTERM, prints a report and exits
//   0  every promise held (warnings may have been printed),
//   1  a promise was broken (each one is listed under "FAILED"),
//   2  bad arguments, or the soak could not be set up (no scenes, DDS refused an entity, ...).
#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "node_process.hpp"
#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/types.hpp"
#include "sngnn2d/validate.hpp"
#include "soak_scenes.hpp"
#include "soak_stats.hpp"

namespace {

namespace fs = std::filesystem;
namespace comp = sngnn2d::component;
namespace fdds = eprosima::fastdds::dds;
namespace soak = sngnn2d::soak;
using json = nlohmann::json;
using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;

constexpr int kExitPass = 0;
constexpr int kExitBroken = 1;
constexpr int kExitSetup = 2;

std::atomic<bool> g_interrupted{false};
void onSignal(int) {
  g_interrupted = true;
}

// ---- options -----------------------------------------------------------------------------------

struct Options {
  std::string node_exe = SNGNN2D_NODE_EXE;
  std::string model = std::string(SNGNN2D_SOURCE_DIR) + "/models/sngnn2d.model";
  std::string qos = std::string(SNGNN2D_SOURCE_DIR) + "/qos/sngnn2d_qos.xml";
  std::string scenes = std::string(SNGNN2D_SOURCE_DIR) + "/examples/scenes/demo.jsonl";
  std::string profile = "sngnn2d_participant_localhost";
  int domain = -1;  // -1: derived from the pid
  int robots = 5;
  double rate_hz = 30.0;
  double duration_s = 600.0;
  double invalid_fraction = 0.01;
  double warmup_s = -1.0;  // -1: max(10 s, 10 % of the duration)
  int node_threads = 1;
  double node_expiry_s = -1.0;  // -1: the node's default
  std::uint64_t seed = 1;
  std::string report;
  std::string node_log;
  // Thresholds (README.md justifies them).
  double rss_growth_mib = 4.0;
  double rss_growth_percent = 5.0;
  double rss_slope_kib_per_min = 64.0;
  double slope_min_window_s = 240.0;
  double max_lost_fraction = 0.01;
};

// ---- what was sent, and the check of every map against it ------------------------------------

struct Sent {
  std::int64_t stamp_ns = 0;
  bool valid = false;
  bool answered = false;
};

std::int64_t stampNs(const builtin_interfaces::msg::dds_::Time_& t) {
  return static_cast<std::int64_t>(t.sec()) * 1'000'000'000 + t.nanosec();
}

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Anomalies a map can show; any of them breaks a promise.
struct MapAnomalies {
  std::uint64_t unknown_robot = 0;      // robot_id not one of ours
  std::uint64_t unknown_sequence = 0;   // a sequence number we never sent for that robot
  std::uint64_t for_invalid_scene = 0;  // an answer to a scene the node should have rejected
  std::uint64_t stamp_mismatch = 0;     // stamp differs from the scene's with that sequence
  std::uint64_t duplicate = 0;          // a second map for one scene
  std::uint64_t out_of_order = 0;       // older than a map already received for the robot
  std::uint64_t bad_values = 0;         // not 73 x 73, or a cost outside [0, 1]
  std::vector<std::string> examples;    // the first few, for the report
  std::uint64_t total() const {
    return unknown_robot + unknown_sequence + for_invalid_scene + stamp_mismatch + duplicate +
           out_of_order + bad_values;
  }
};

class Ledger {
 public:
  explicit Ledger(const std::vector<std::string>& robots) : robots_(robots) {
    for (std::size_t i = 0; i < robots.size(); ++i) index_[robots[i]] = i;
    sent_.resize(robots.size());
    last_answered_.assign(robots.size(), 0);
  }

  /// Records scene `seq` (1, 2, ... per robot) of robot `r`.
  void record(std::size_t r, std::uint32_t seq, std::int64_t stamp_ns, bool valid) {
    std::lock_guard lock(mutex_);
    auto& v = sent_[r];
    if (v.size() < seq) v.resize(seq);
    v[seq - 1] = {stamp_ns, valid, false};
  }

  /// Checks one map; records its latency when it answers a scene we sent.
  void onMap(const comp::msg::KeyedCostMap_& m, std::int64_t arrival_ns) {
    const std::string robot = m.robot_id().to_string();
    const std::uint32_t seq = m.sequence_number();
    const std::int64_t stamp = stampNs(m.header().stamp());
    bool values_ok = m.info().width() == static_cast<std::uint32_t>(sngnn2d::kMapSize) &&
                     m.info().height() == static_cast<std::uint32_t>(sngnn2d::kMapSize) &&
                     m.cost().size() == static_cast<std::size_t>(sngnn2d::kMapCells);
    for (float c : m.cost()) values_ok = values_ok && c >= 0.0f && c <= 1.0f;  // false for NaN
    std::lock_guard lock(mutex_);
    ++maps_;
    if (!values_ok) anomaly(anomalies_.bad_values, "bad values", robot, seq);
    const auto it = index_.find(robot);
    if (it == index_.end()) return anomaly(anomalies_.unknown_robot, "unknown robot", robot, seq);
    const std::size_t r = it->second;
    auto& v = sent_[r];
    if (seq == 0 || seq > v.size() || v[seq - 1].stamp_ns == 0) {
      return anomaly(anomalies_.unknown_sequence, "unknown sequence", robot, seq);
    }
    Sent& s = v[seq - 1];
    if (!s.valid) anomaly(anomalies_.for_invalid_scene, "map for an invalid scene", robot, seq);
    if (s.stamp_ns != stamp) anomaly(anomalies_.stamp_mismatch, "stamp mismatch", robot, seq);
    if (s.answered) anomaly(anomalies_.duplicate, "duplicate", robot, seq);
    if (seq < last_answered_[r]) anomaly(anomalies_.out_of_order, "out of order", robot, seq);
    s.answered = true;
    last_answered_[r] = std::max(last_answered_[r], seq);
    latency_us_.push_back(static_cast<double>(arrival_ns - s.stamp_ns) * 1e-3);
    latency_at_ns_.push_back(arrival_ns);
  }

  std::uint64_t maps() const {
    std::lock_guard lock(mutex_);
    return maps_;
  }
  MapAnomalies anomalies() const {
    std::lock_guard lock(mutex_);
    return anomalies_;
  }
  /// Latencies [us] of maps that arrived at or after `from_ns` (wall clock).
  std::vector<double> latencies(std::int64_t from_ns = 0) const {
    std::lock_guard lock(mutex_);
    std::vector<double> out;
    out.reserve(latency_us_.size());
    for (std::size_t i = 0; i < latency_us_.size(); ++i) {
      if (latency_at_ns_[i] >= from_ns) out.push_back(latency_us_[i]);
    }
    return out;
  }

 private:
  void anomaly(std::uint64_t& counter, const char* what, const std::string& robot,
               std::uint32_t seq) {
    ++counter;
    if (anomalies_.examples.size() < 10) {
      anomalies_.examples.push_back(std::string(what) + ": robot '" + robot + "' sequence " +
                                    std::to_string(seq));
    }
  }

  std::vector<std::string> robots_;
  std::unordered_map<std::string, std::size_t> index_;
  mutable std::mutex mutex_;
  std::vector<std::vector<Sent>> sent_;
  std::vector<std::uint32_t> last_answered_;
  std::uint64_t maps_ = 0;
  MapAnomalies anomalies_;
  std::vector<double> latency_us_;
  std::vector<std::int64_t> latency_at_ns_;
};

// ---- DDS listeners -----------------------------------------------------------------------------

class MapListener : public fdds::DataReaderListener {
 public:
  explicit MapListener(Ledger& ledger) : ledger_(ledger) {}
  void on_data_available(fdds::DataReader* reader) override {
    comp::msg::KeyedCostMap_ m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) ledger_.onMap(m, nowNs());
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    matched = s.current_count;
  }
  std::atomic<int> matched{0};

 private:
  Ledger& ledger_;
};

class StatusListener : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    comp::msg::Status_ m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex_);
      last_ = m;
      ++count_;
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    matched = s.current_count;
  }
  std::optional<comp::msg::Status_> last() const {
    std::lock_guard lock(mutex_);
    return last_;
  }
  std::uint64_t count() const {
    std::lock_guard lock(mutex_);
    return count_;
  }
  std::atomic<int> matched{0};

 private:
  mutable std::mutex mutex_;
  std::optional<comp::msg::Status_> last_;
  std::uint64_t count_ = 0;
};

class WriterMatch : public fdds::DataWriterListener {
 public:
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched = s.current_count;
  }
  std::atomic<int> matched{0};
};

// Polls `done` until it holds, `timeout` passes or (when `interruptible`) Ctrl-C is pressed.
bool waitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
               bool interruptible = true) {
  const auto end = SteadyClock::now() + timeout;
  while (!done()) {
    if (SteadyClock::now() > end || (interruptible && g_interrupted)) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

// ---- the report ------------------------------------------------------------------------------

std::string fixed(double v, int digits = 2) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
std::string mib(double kib) {
  return fixed(kib / 1024.0, 2) + " MiB";
}
std::string ms(double us) {
  return fixed(us / 1000.0, 2) + " ms";
}

struct Verdict {
  std::vector<std::string> failures;
  std::vector<std::string> warnings;
  void fail(const std::string& s) { failures.push_back(s); }
  void warn(const std::string& s) { warnings.push_back(s); }
};

// Every scene the node received ends in exactly one of these counters once it is idle.
std::uint64_t accountedFor(const comp::msg::Status_& s) {
  return s.published() + s.dropped_stale() + s.dropped_expired() + s.rejected_invalid() +
         s.write_failed();
}

// The node's counters as its own log prints them when it stops (log level info).
std::optional<std::array<std::uint64_t, 5>> finalCountsFromLog(const std::string& log) {
  static const std::regex re(
      "received ([0-9]+), published ([0-9]+), dropped stale ([0-9]+), expired ([0-9]+), "
      "rejected ([0-9]+)");
  std::optional<std::array<std::uint64_t, 5>> found;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator();
       ++it) {
    std::array<std::uint64_t, 5> v{};
    for (int i = 0; i < 5; ++i) v[i] = std::stoull((*it)[i + 1].str());
    found = v;
  }
  return found;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "soak_node: runs sngnn2d_node under a steady load of N robots at R Hz for D seconds, with "
      "invalid scenes mixed in, and checks its promises (tests/soak/README.md)"};
  app.add_option("--node", o.node_exe, "sngnn2d_node executable")->check(CLI::ExistingFile);
  app.add_option("--model", o.model, "Model file for the node")->capture_default_str();
  app.add_option("--qos", o.qos, "Fast DDS XML profiles (node and soak)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--scenes", o.scenes, "SocNav1 JSON lines the valid scenes are drawn from")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app.add_option("--profile", o.profile, "Participant profile (node and soak)")
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id (default: 160 + pid % 70)")
      ->check(CLI::Range(0, 232));
  app.add_option("--robots", o.robots,
                 "Robots, each with its own robot_id (at most the node's max_robots, 64)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--rate", o.rate_hz, "Scenes per second per robot [Hz]")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "Publishing time [s]")
      ->check(CLI::Range(5.0, 1e6))
      ->capture_default_str();
  app.add_option("--invalid-fraction", o.invalid_fraction, "Fraction of invalid scenes")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--warmup", o.warmup_s,
                 "RSS start is taken after this [s] (default: max(10 s, 10 % of --duration))");
  app.add_option("--threads", o.node_threads, "The node's worker threads")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--expiry", o.node_expiry_s, "The node's --expiry [s] (default: the node's)");
  app.add_option("--seed", o.seed, "Seed of the scene draws")->capture_default_str();
  app.add_option("--report", o.report, "Also write the report as JSON to this file");
  app.add_option("--node-log", o.node_log, "Keep the node's output in this file");
  app.add_option("--rss-growth-mib", o.rss_growth_mib, "RSS growth limit, absolute [MiB]")
      ->capture_default_str();
  app.add_option("--rss-growth-percent", o.rss_growth_percent,
                 "RSS growth limit, relative to the start [%] (the larger limit applies)")
      ->capture_default_str();
  app.add_option("--rss-slope-kib-per-min", o.rss_slope_kib_per_min,
                 "RSS slope limit over the second half [KiB/min]")
      ->capture_default_str();
  app.add_option("--slope-min-window", o.slope_min_window_s,
                 "A slope above the limit fails only over a window this long [s], warns otherwise")
      ->capture_default_str();
  app.add_option("--max-lost-fraction", o.max_lost_fraction,
                 "Scenes (or maps) lost by the best-effort transport above this fraction fail")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitPass : kExitSetup;
  }
  if (o.domain < 0) o.domain = 160 + static_cast<int>(::getpid() % 70);  // navsim test: 150
  if (o.warmup_s < 0) o.warmup_s = std::max(10.0, 0.1 * o.duration_s);
  if (o.warmup_s >= o.duration_s / 2) {
    std::cerr << "soak_node: --warmup " << o.warmup_s << " s must be below half of --duration\n";
    return kExitSetup;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);

  const sngnn2d::SceneLimits limits = comp::ComponentConfig{}.limits;  // the node's defaults

  // Valid scenes, as messages (robot frame, identity pose).
  std::vector<comp::msg::KeyedScene_> base;
  try {
    for (auto& record : sngnn2d::readSocNav1File(o.scenes)) {
      if (!record.scene) {
        std::cerr << "soak_node: " << o.scenes << ":" << record.line_number
                  << ": skipped: " << record.error << '\n';
        continue;
      }
      if (auto error = sngnn2d::checkScene(*record.scene, limits)) {
        std::cerr << "soak_node: " << o.scenes << ":" << record.line_number
                  << ": skipped: " << *error << '\n';
        continue;
      }
      comp::msg::KeyedScene_ m;
      comp::sceneToMsg(*record.scene, m);
      m.header().frame_id("base_link");
      base.push_back(std::move(m));
    }
  } catch (const std::exception& e) {
    std::cerr << "soak_node: " << e.what() << '\n';
    return kExitSetup;
  }
  if (base.empty()) {
    std::cerr << "soak_node: no valid scene in " << o.scenes << '\n';
    return kExitSetup;
  }

  const fs::path tmp = fs::temp_directory_path() / ("sngnn2d_soak_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{tmp};
  const fs::path yaml = tmp / "node.yaml";
  std::ofstream(yaml) << "qos: {participant: " << o.profile << "}\n"
                      << "status_period_s: 0.5\nlog_level: info\n";
  std::vector<std::string> node_args = {"--model",   o.model,
                                        "--config",  yaml.string(),
                                        "--domain",  std::to_string(o.domain),
                                        "--qos",     o.qos,
                                        "--threads", std::to_string(o.node_threads)};
  if (o.node_expiry_s >= 0) {
    node_args.push_back("--expiry");
    node_args.push_back(std::to_string(o.node_expiry_s));
  }
  const fs::path node_log = o.node_log.empty() ? tmp / "node.log" : fs::path(o.node_log);

  std::cout << "soak_node: " << o.robots << " robot(s) x " << o.rate_hz << " Hz for "
            << o.duration_s << " s, invalid fraction " << o.invalid_fraction << ", domain "
            << o.domain << ", model " << o.model << std::endl;

  Verdict verdict;
  soak::NodeProcess node(o.node_exe, node_args, node_log);
  const auto ready = waitUntil(
      [&] { return node.output().find("ready on domain") != std::string::npos || node.poll(); },
      30s);
  if (!ready || node.poll()) {
    std::cerr << "soak_node: the node did not start ("
              << (node.poll() ? node.poll()->str() : std::string("no 'ready' line in 30 s"))
              << "); its output:\n"
              << node.tail(30);
    return kExitBroken;
  }

  std::vector<std::string> robot_ids;
  for (int r = 0; r < o.robots; ++r) {
    std::ostringstream id;
    id << "soak_r" << std::setw(2) << std::setfill('0') << r;
    robot_ids.push_back(id.str());
  }
  Ledger ledger(robot_ids);
  MapListener map_listener(ledger);
  StatusListener status_listener;
  WriterMatch writer_match;

  // Entities: declared so that children are destroyed before their parents.
  comp::ParticipantPtr participant;
  comp::PublisherPtr publisher;
  comp::SubscriberPtr subscriber;
  comp::TopicPtr scene_topic, map_topic, status_topic;
  comp::WriterPtr writer;
  comp::ReaderPtr map_reader, status_reader;
  try {
    comp::loadQosFile(o.qos);
    participant = comp::makeParticipant(o.domain, o.profile);
    comp::registerType(*participant, fdds::TypeSupport(new comp::KeyedScenePubSubType()));
    comp::registerType(*participant, fdds::TypeSupport(new comp::KeyedCostMapPubSubType()));
    comp::registerType(*participant, fdds::TypeSupport(new comp::msg::Status_PubSubType()));
    publisher = comp::makePublisher(*participant);
    subscriber = comp::makeSubscriber(*participant);
    scene_topic = comp::makeTopic(*participant, "sngnn2d/scene", comp::kKeyedSceneTypeName);
    map_topic = comp::makeTopic(*participant, "sngnn2d/costmap", comp::kKeyedCostMapTypeName);
    status_topic = comp::makeTopic(*participant, "sngnn2d/status", comp::kStatusTypeName);
    // The node's defaults: real-time scenes and maps, reliable status.
    fdds::DataWriterQos wq;
    fdds::DataReaderQos mq, sq;
    if (publisher->get_datawriter_qos_from_profile("sngnn2d_realtime", wq) !=
            ReturnCode_t::RETCODE_OK ||
        subscriber->get_datareader_qos_from_profile("sngnn2d_realtime", mq) !=
            ReturnCode_t::RETCODE_OK ||
        subscriber->get_datareader_qos_from_profile("sngnn2d_reliable", sq) !=
            ReturnCode_t::RETCODE_OK) {
      std::cerr << "soak_node: profiles sngnn2d_realtime / sngnn2d_reliable not in " << o.qos
                << '\n';
      return kExitSetup;
    }
    // Keyed endpoints hold one instance per robot id, whatever the profile's resource limits say
    // (Fast DDS's default is 10 instances). Twice as many as robot ids: fastddsgen 2.3's getKey
    // leaves the bytes of a longer key written before in the 16-byte key hash, so the empty
    // robot_id of the invalid scenes becomes one instance per robot id written before it.
    auto sizeForRobots = [&](auto& qos) {
      auto& l = qos.resource_limits();
      l.max_instances = 2 * o.robots + 1;
      l.max_samples_per_instance = std::max(1, qos.history().depth);
      l.max_samples = l.max_instances * l.max_samples_per_instance;
      l.allocated_samples = std::min(l.allocated_samples, l.max_samples);
    };
    sizeForRobots(wq);
    sizeForRobots(mq);
    status_reader = comp::makeReader(*subscriber, *status_topic, sq, &status_listener);
    map_reader = comp::makeReader(*subscriber, *map_topic, mq, &map_listener);
    writer = comp::makeWriter(*publisher, *scene_topic, wq, &writer_match);
  } catch (const std::exception& e) {
    std::cerr << "soak_node: " << e.what() << '\n';
    return kExitSetup;
  }

  // Both directions matched on both sides: our endpoints see the node's, and the node's Status
  // says its reader and writer see ours.
  const bool matched = waitUntil(
      [&] {
        if (node.poll()) return true;
        const auto s = status_listener.last();
        return writer_match.matched > 0 && map_listener.matched > 0 &&
               status_listener.matched > 0 && s && s->matched_scene_writers() > 0 &&
               s->matched_map_readers() > 0;
      },
      30s);
  if (!matched || node.poll()) {
    std::cerr << "soak_node: no match with the node in 30 s (writer " << writer_match.matched
              << ", map reader " << map_listener.matched << ", status reader "
              << status_listener.matched << ")"
              << (node.poll() ? ", node " + node.poll()->str() : std::string()) << "; its output:\n"
              << node.tail(30);
    return kExitBroken;
  }

  // Memory sampler: once a second, and once before the first scene (idle).
  std::mutex samples_mutex;
  std::vector<soak::ProcSample> samples;
  std::atomic<bool> sampling{true};
  std::optional<soak::ExitStatus> died;  // set by the sampler when the node ends on its own
  std::optional<soak::ProcSample> idle = soak::readProc(node.pid());
  const auto t0 = SteadyClock::now();
  std::thread sampler([&] {
    auto next = t0;
    while (sampling) {
      if (auto s = soak::readProc(node.pid())) {
        s->t_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
        std::lock_guard lock(samples_mutex);
        samples.push_back(*s);
      }
      if (auto e = node.poll()) {
        std::lock_guard lock(samples_mutex);
        died = e;
        return;
      }
      next += 1s;
      while (sampling && SteadyClock::now() < next) std::this_thread::sleep_for(20ms);
    }
  });
  auto nodeDied = [&] {
    std::lock_guard lock(samples_mutex);
    return died.has_value();
  };

  // Publishing: every tick one scene per robot, stamped at its write.
  std::mt19937_64 rng(o.seed);
  std::bernoulli_distribution invalid_draw(o.invalid_fraction);
  std::vector<std::uint32_t> seq(robot_ids.size(), 0);
  std::uint64_t valid_sent = 0, invalid_sent = 0, write_failures = 0;
  std::map<std::string, std::uint64_t> invalid_by_kind;
  std::size_t next_kind = 0;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto publish_end = t0 + std::chrono::duration_cast<SteadyClock::duration>(
                                    std::chrono::duration<double>(o.duration_s));
  std::int64_t last_write_ns = 0;
  const std::int64_t second_half_ns = nowNs() + static_cast<std::int64_t>(o.duration_s * 0.5e9);
  std::uint64_t tick = 0;
  for (auto next = t0; next < publish_end && !g_interrupted && !nodeDied(); next += period) {
    std::this_thread::sleep_until(next);
    for (std::size_t r = 0; r < robot_ids.size(); ++r) {
      comp::msg::KeyedScene_ m = base[(tick + r) % base.size()];
      soak::jitter(m, rng);
      m.robot_id(robot_ids[r]);
      m.sequence_number(++seq[r]);
      const bool invalid = invalid_draw(rng);
      const char* kind_name = nullptr;
      if (invalid) {
        const soak::InvalidKind kind = soak::kInvalidKinds[next_kind++ % soak::kInvalidKindCount];
        soak::spoil(m, kind, limits);
        kind_name = soak::toString(kind);
      }
      m.header().stamp(comp::stampNow());
      const std::int64_t stamp = stampNs(m.header().stamp());
      ledger.record(r, seq[r], stamp, !invalid);
      if (writer->write(&m)) {
        ++(invalid ? invalid_sent : valid_sent);
        if (kind_name) ++invalid_by_kind[kind_name];
        last_write_ns = stamp;
      } else {
        ++write_failures;
      }
    }
    ++tick;
  }
  const double published_for_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  sampling = false;
  sampler.join();
  if (g_interrupted) verdict.warn("interrupted after " + fixed(published_for_s, 1) + " s");

  // Drain: the node's counters balance and two Status samples newer than the last scene agree.
  std::optional<comp::msg::Status_> final_status;
  if (!nodeDied()) {
    std::optional<comp::msg::Status_> previous;
    waitUntil(
        [&] {
          const auto s = status_listener.last();
          if (!s) return false;
          const std::int64_t stamp = stampNs(s->header().stamp());
          if (stamp <= last_write_ns) return false;
          if (previous && stampNs(previous->header().stamp()) == stamp) return false;  // seen
          final_status = s;
          const bool balanced = s->received() == accountedFor(*s);
          const bool stable = previous && previous->received() == s->received() &&
                              previous->published() == s->published();
          previous = s;
          return balanced && stable;
        },
        15s, false);
  }
  std::this_thread::sleep_for(200ms);  // the last maps in flight (best effort, no ack to wait for)

  // Stop: SIGTERM, exit 0 expected.
  std::optional<soak::ExitStatus> exit_status;
  bool died_early = false;
  {
    std::lock_guard lock(samples_mutex);
    died_early = died.has_value();
    exit_status = died;
  }
  if (!died_early) {
    node.signal(SIGTERM);
    exit_status = node.wait(30s);
  }
  // Our endpoints go before the figures are read: no callback runs while we report.
  writer.reset();
  map_reader.reset();
  status_reader.reset();

  // ---- figures -------------------------------------------------------------------------------
  const std::uint64_t sent = valid_sent + invalid_sent;
  const std::uint64_t maps = ledger.maps();
  const MapAnomalies anomalies = ledger.anomalies();
  const std::vector<double> lat = ledger.latencies();
  const std::vector<double> lat2 = ledger.latencies(second_half_ns);

  std::vector<soak::ProcSample> proc;
  {
    std::lock_guard lock(samples_mutex);
    proc = samples;
  }
  const double end_t = std::min(published_for_s, o.duration_s);
  std::optional<soak::ProcSample> rss_start, rss_end;
  std::uint64_t rss_max = 0, rss_max_after_warmup = 0;
  std::vector<double> half_t, half_rss;
  for (const auto& s : proc) {
    rss_max = std::max(rss_max, s.vm_rss_kib);
    if (s.t_s >= o.warmup_s) {
      if (!rss_start) rss_start = s;
      rss_max_after_warmup = std::max(rss_max_after_warmup, s.vm_rss_kib);
    }
    if (s.t_s <= end_t + 0.5) rss_end = s;
    if (s.t_s >= end_t / 2 && s.t_s <= end_t + 0.5) {
      half_t.push_back(s.t_s / 60.0);
      half_rss.push_back(static_cast<double>(s.vm_rss_kib));
    }
  }
  const std::optional<double> slope = soak::leastSquaresSlope(half_t, half_rss);  // KiB/min
  const double slope_window_s = half_t.empty() ? 0.0 : (half_t.back() - half_t.front()) * 60.0;

  // ---- promises ------------------------------------------------------------------------------
  if (died_early) {
    verdict.fail("the node ended during the soak: " + exit_status->str());
  } else if (!exit_status) {
    verdict.fail("the node did not exit within 30 s of SIGTERM");
  } else if (exit_status->signalled || exit_status->code != 0) {
    verdict.fail("the node's exit after SIGTERM: " + exit_status->str() + ", expected exit code 0");
  }
  if (write_failures > 0) {
    verdict.warn(std::to_string(write_failures) + " write(s) refused by our own writer");
  }
  std::uint64_t lost = 0;
  if (!final_status) {
    if (!died_early) verdict.fail("no Status sample from the node after the last scene");
  } else {
    const auto& s = *final_status;
    const std::uint64_t accounted = accountedFor(s);
    if (s.received() > sent) {
      verdict.fail("the node received " + std::to_string(s.received()) + " scenes, more than the " +
                   std::to_string(sent) + " sent (another writer on domain " +
                   std::to_string(o.domain) + "?)");
    } else {
      lost = sent - s.received();
    }
    if (accounted != s.received()) {
      verdict.fail(
          "published + dropped_stale + dropped_expired + rejected_invalid + "
          "write_failed = " +
          std::to_string(accounted) + " != received = " + std::to_string(s.received()) +
          ": scenes lost inside the node");
    }
    // A scene lost on the wire may have been an invalid one: the exact count is owed only when
    // nothing was lost; otherwise at most `lost` invalid scenes may be missing.
    if (s.rejected_invalid() > invalid_sent) {
      verdict.fail("rejected_invalid = " + std::to_string(s.rejected_invalid()) +
                   " > invalid scenes sent = " + std::to_string(invalid_sent) +
                   ": valid scenes were rejected (last_error: " + s.last_error() + ")");
    } else if (s.rejected_invalid() + lost < invalid_sent) {
      verdict.fail("rejected_invalid = " + std::to_string(s.rejected_invalid()) +
                   " < invalid scenes sent = " + std::to_string(invalid_sent) +
                   (lost ? " - " + std::to_string(lost) + " lost" : std::string()) +
                   ": invalid scenes were accepted");
    }
    if (lost > 0) {
      const double f =
          static_cast<double>(lost) / static_cast<double>(std::max<std::uint64_t>(sent, 1));
      const std::string text = std::to_string(lost) + " scene(s) (" + fixed(100.0 * f, 3) +
                               " %) sent but never received by the node (best-effort, keep-last-1 "
                               "reader: replaced or dropped in transport)";
      if (f > o.max_lost_fraction) {
        verdict.fail(text + ", above --max-lost-fraction " + fixed(o.max_lost_fraction, 4));
      } else {
        verdict.warn(text);
      }
    }
    if (maps > s.published()) {
      verdict.fail(std::to_string(maps) + " maps received, more than the " +
                   std::to_string(s.published()) + " the node published");
    } else if (maps < s.published()) {
      const double f = static_cast<double>(s.published() - maps) /
                       static_cast<double>(std::max<std::uint64_t>(s.published(), 1));
      const std::string text = std::to_string(s.published() - maps) + " map(s) (" +
                               fixed(100.0 * f, 3) + " %) published but not received";
      if (f > o.max_lost_fraction) {
        verdict.fail(text + ", above --max-lost-fraction " + fixed(o.max_lost_fraction, 4));
      } else {
        verdict.warn(text);
      }
    }
    if (s.write_failed() > 0) {
      verdict.fail("the node's map writer refused " + std::to_string(s.write_failed()) +
                   " map(s) (write_failed)");
    }
    if (s.dropped_expired() > 0) {
      verdict.warn(std::to_string(s.dropped_expired()) +
                   " scene(s) expired in the node (older than its expiry when their turn came)");
    }
    if (s.incompatible_qos() > 0) {
      verdict.warn("the node reports " + std::to_string(s.incompatible_qos()) +
                   " incompatible-QoS event(s)");
    }
    if (const auto logged = finalCountsFromLog(node.output())) {
      const std::array<std::uint64_t, 5> st = {s.received(), s.published(), s.dropped_stale(),
                                               s.dropped_expired(), s.rejected_invalid()};
      if (*logged != st) {
        verdict.warn("the node's final log line differs from its last Status sample");
      }
    }
  }
  if (anomalies.total() > 0) {
    std::string text = std::to_string(anomalies.total()) + " map(s) not matching a scene sent:";
    for (const auto& e : anomalies.examples) text += "\n      " + e;
    verdict.fail(text);
  }
  const double growth_limit_kib = std::max(
      o.rss_growth_mib * 1024.0,
      rss_start ? o.rss_growth_percent / 100.0 * static_cast<double>(rss_start->vm_rss_kib) : 0.0);
  double growth_kib = 0.0;
  if (rss_start && rss_end) {
    growth_kib =
        static_cast<double>(rss_end->vm_rss_kib) - static_cast<double>(rss_start->vm_rss_kib);
    if (growth_kib > growth_limit_kib) {
      verdict.fail("node RSS grew by " + mib(growth_kib) + " between " + fixed(rss_start->t_s, 0) +
                   " s and " + fixed(rss_end->t_s, 0) + " s, above the limit of " +
                   mib(growth_limit_kib));
    }
  } else if (!died_early) {
    verdict.fail("no RSS sample after the warm-up");
  }
  if (slope && *slope > o.rss_slope_kib_per_min) {
    const std::string text = "node RSS slope over the second half " + fixed(*slope, 1) +
                             " KiB/min, above the limit of " + fixed(o.rss_slope_kib_per_min, 1) +
                             " KiB/min";
    if (slope_window_s >= o.slope_min_window_s) {
      verdict.fail(text);
    } else {
      verdict.warn(text + " (window " + fixed(slope_window_s, 0) + " s, shorter than " +
                   fixed(o.slope_min_window_s, 0) + " s: not conclusive)");
    }
  }
  if (rss_start && rss_end && rss_end->threads != rss_start->threads) {
    verdict.warn("node threads " + std::to_string(rss_start->threads) + " -> " +
                 std::to_string(rss_end->threads));
  }
  if (rss_start && rss_end && rss_end->open_fds > rss_start->open_fds + 8) {
    verdict.fail("node open file descriptors " + std::to_string(rss_start->open_fds) + " -> " +
                 std::to_string(rss_end->open_fds));
  }

  // ---- report --------------------------------------------------------------------------------
  json j;
  j["config"] = {{"robots", o.robots},
                 {"rate_hz", o.rate_hz},
                 {"duration_s", o.duration_s},
                 {"published_for_s", published_for_s},
                 {"invalid_fraction", o.invalid_fraction},
                 {"warmup_s", o.warmup_s},
                 {"domain", o.domain},
                 {"model", o.model},
                 {"scenes", o.scenes},
                 {"profile", o.profile},
                 {"node_threads", o.node_threads},
                 {"seed", o.seed}};
  j["sent"] = {{"total", sent},
               {"valid", valid_sent},
               {"invalid", invalid_sent},
               {"invalid_by_kind", invalid_by_kind},
               {"write_failures", write_failures}};
  if (final_status) {
    const auto& s = *final_status;
    j["node_status"] = {{"received", s.received()},
                        {"published", s.published()},
                        {"dropped_stale", s.dropped_stale()},
                        {"dropped_expired", s.dropped_expired()},
                        {"rejected_invalid", s.rejected_invalid()},
                        {"write_failed", s.write_failed()},
                        {"lost_before_node", lost},
                        {"robots", s.robots()},
                        {"incompatible_qos", s.incompatible_qos()},
                        {"last_error", s.last_error()},
                        {"latency_p50_us", s.latency_p50_us()},
                        {"latency_p99_us", s.latency_p99_us()},
                        {"latency_max_us", s.latency_max_us()},
                        {"inference_p50_us", s.inference_p50_us()},
                        {"inference_p99_us", s.inference_p99_us()},
                        {"status_samples", status_listener.count()}};
  }
  j["maps"] = {{"received", maps},
               {"anomalies",
                {{"unknown_robot", anomalies.unknown_robot},
                 {"unknown_sequence", anomalies.unknown_sequence},
                 {"for_invalid_scene", anomalies.for_invalid_scene},
                 {"stamp_mismatch", anomalies.stamp_mismatch},
                 {"duplicate", anomalies.duplicate},
                 {"out_of_order", anomalies.out_of_order},
                 {"bad_values", anomalies.bad_values},
                 {"examples", anomalies.examples}}}};
  j["latency_us"] = {{"count", lat.size()},
                     {"p50", soak::quantile(lat, 0.5)},
                     {"p90", soak::quantile(lat, 0.9)},
                     {"p99", soak::quantile(lat, 0.99)},
                     {"max", soak::quantile(lat, 1.0)},
                     {"second_half_p50", soak::quantile(lat2, 0.5)},
                     {"second_half_p99", soak::quantile(lat2, 0.99)}};
  auto procJson = [](const soak::ProcSample& s) {
    return json{{"t_s", s.t_s},
                {"vm_rss_kib", s.vm_rss_kib},
                {"rss_anon_kib", s.rss_anon_kib},
                {"rss_file_kib", s.rss_file_kib},
                {"rss_shmem_kib", s.rss_shmem_kib},
                {"threads", s.threads},
                {"open_fds", s.open_fds}};
  };
  j["rss"] = {{"growth_kib", growth_kib},
              {"growth_limit_kib", growth_limit_kib},
              {"max_kib", rss_max},
              {"max_after_warmup_kib", rss_max_after_warmup},
              {"slope_kib_per_min", slope ? json(*slope) : json(nullptr)},
              {"slope_window_s", slope_window_s},
              {"slope_limit_kib_per_min", o.rss_slope_kib_per_min},
              {"samples", proc.size()}};
  if (idle) j["rss"]["idle"] = procJson(*idle);
  if (rss_start) j["rss"]["start"] = procJson(*rss_start);
  if (rss_end) j["rss"]["end"] = procJson(*rss_end);
  if (!proc.empty()) j["rss"]["vm_hwm_kib"] = proc.back().vm_hwm_kib;
  j["node_exit"] = exit_status ? json(exit_status->str()) : json("did not exit");
  j["failures"] = verdict.failures;
  j["warnings"] = verdict.warnings;
  j["pass"] = verdict.failures.empty();

  std::ostringstream r;
  r << "\n== sngnn2d_node soak report ==\n"
    << "load          : " << o.robots << " robot(s) x " << o.rate_hz << " Hz, "
    << fixed(published_for_s, 1) << " s, invalid fraction " << o.invalid_fraction << ", node "
    << o.node_threads << " worker(s), domain " << o.domain << "\n"
    << "scenes sent   : " << sent << " (valid " << valid_sent << ", invalid " << invalid_sent;
  for (const auto& [k, n] : invalid_by_kind) r << "; " << k << " " << n;
  r << ")\n";
  if (final_status) {
    const auto& s = *final_status;
    r << "node status   : received " << s.received() << ", published " << s.published()
      << ", dropped_stale " << s.dropped_stale() << ", dropped_expired " << s.dropped_expired()
      << ", rejected_invalid " << s.rejected_invalid() << ", write_failed " << s.write_failed()
      << "; lost before the node " << lost << "\n"
      << "node latency  : arrival -> publication p50 " << ms(s.latency_p50_us()) << ", p99 "
      << ms(s.latency_p99_us()) << ", max " << ms(s.latency_max_us()) << "; engine p50 "
      << ms(s.inference_p50_us()) << ", p99 " << ms(s.inference_p99_us()) << " (last 1024 maps)\n";
  } else {
    r << "node status   : none after the last scene\n";
  }
  r << "maps received : " << maps << ", not matching a scene sent: " << anomalies.total() << "\n"
    << "latency       : stamp -> map arrival p50 " << ms(soak::quantile(lat, 0.5)) << ", p90 "
    << ms(soak::quantile(lat, 0.9)) << ", p99 " << ms(soak::quantile(lat, 0.99)) << ", max "
    << ms(soak::quantile(lat, 1.0)) << " (" << lat.size() << " maps); second half p50 "
    << ms(soak::quantile(lat2, 0.5)) << ", p99 " << ms(soak::quantile(lat2, 0.99)) << "\n";
  if (idle) r << "node RSS idle : " << mib(static_cast<double>(idle->vm_rss_kib)) << "\n";
  if (rss_start && rss_end) {
    r << "node RSS      : start " << mib(static_cast<double>(rss_start->vm_rss_kib))
      << " (t = " << fixed(rss_start->t_s, 0) << " s; anon "
      << mib(static_cast<double>(rss_start->rss_anon_kib)) << ", shmem "
      << mib(static_cast<double>(rss_start->rss_shmem_kib)) << "), end "
      << mib(static_cast<double>(rss_end->vm_rss_kib)) << " (t = " << fixed(rss_end->t_s, 0)
      << " s; anon " << mib(static_cast<double>(rss_end->rss_anon_kib)) << ", shmem "
      << mib(static_cast<double>(rss_end->rss_shmem_kib)) << "), growth " << fixed(growth_kib, 0)
      << " KiB (limit " << fixed(growth_limit_kib, 0) << " KiB)\n"
      << "              : max " << mib(static_cast<double>(rss_max)) << " (after warm-up "
      << mib(static_cast<double>(rss_max_after_warmup)) << "), slope over the second half "
      << (slope ? fixed(*slope, 1) : std::string("n/a")) << " KiB/min (limit "
      << fixed(o.rss_slope_kib_per_min, 1) << ", window " << fixed(slope_window_s, 0)
      << " s); threads " << rss_start->threads << " -> " << rss_end->threads << ", fds "
      << rss_start->open_fds << " -> " << rss_end->open_fds << "\n";
  }
  r << "node exit     : " << (exit_status ? exit_status->str() : std::string("did not exit"))
    << (died_early ? " (during the soak)" : " (after SIGTERM)") << "\n";
  for (const auto& w : verdict.warnings) r << "WARNING: " << w << "\n";
  for (const auto& f : verdict.failures) r << "FAILED: " << f << "\n";
  r << "result        : " << (verdict.failures.empty() ? "PASS" : "FAIL") << " ("
    << verdict.failures.size() << " failure(s), " << verdict.warnings.size() << " warning(s))\n";
  std::cout << r.str();
  if (!verdict.failures.empty()) {
    std::cout << "-- last lines of the node's output (" << node.log().string() << ") --\n"
              << node.tail(30);
  }
  if (!o.report.empty()) {
    std::ofstream out(o.report);
    out << j.dump(2) << '\n';
    if (!out) {
      std::cerr << "soak_node: cannot write " << o.report << '\n';
      return kExitSetup;
    }
  }
  return verdict.failures.empty() ? kExitPass : kExitBroken;
}
