// soak_node: sngnn2d_node under a steady load for a long time, as a robot fleet would run it.
// README.md beside this file explains every flag and every figure of the report.
//
// It starts a real sngnn2d_node child process, publishes KeyedScene_ samples for N robots at R Hz
// each for D seconds from its own participant, a fraction F of them invalid (of several kinds,
// soak_scenes.hpp), reads every KeyedCostMap_ (one component::CostMapClient taking every robot's
// maps) and the node's Status_, samples the node's memory once a second, stops the node with
// SIGTERM, prints a report and exits (sngnn2d/base/exit_codes.hpp)
//   0  every promise held (warnings may have been printed),
//   1  a promise was broken (each one is listed under "FAILED"),
//   2  bad arguments, or the soak could not be set up (no scenes, DDS refused an entity, ...).
//
// main() runs the steps in order: options, scenes, node, endpoints, match, load (with the memory
// sampler), drain, stop, promises, report.
#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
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
#include <regex>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "node_process.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/costmap_client.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/errors.hpp"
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

constexpr int kExitPass = sngnn2d::kExitOk;
constexpr int kExitBroken = sngnn2d::kExitSomeFailed;  // a promise broken
constexpr int kExitSetup = sngnn2d::kExitUsage;        // bad arguments, or no soak set up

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
  std::uint64_t bad_values = 0;         // a cost outside [0, 1] (not 73 x 73: malformed below)
  std::uint64_t malformed = 0;          // not 73 x 73 (counted, and dropped, by the client)
  std::vector<std::string> examples;    // the first few, for the report
  std::uint64_t total() const {
    return unknown_robot + unknown_sequence + for_invalid_scene + stamp_mismatch + duplicate +
           out_of_order + bad_values + malformed;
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
    bool values_ok = true;  // the size is checked by the client (MapAnomalies::malformed)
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
  /// The anomalies; `malformed`: the maps the client dropped for their size.
  MapAnomalies anomalies(std::uint64_t malformed) const {
    std::lock_guard lock(mutex_);
    MapAnomalies a = anomalies_;
    a.malformed = malformed;
    if (malformed > 0 && a.examples.size() < 10) {
      a.examples.push_back(std::to_string(malformed) + " map(s) not 73 x 73");
    }
    return a;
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

// ---- DDS endpoints -----------------------------------------------------------------------------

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

// ---- the steps of main() -----------------------------------------------------------------------

/// Parses the flags into `o`; an exit code when the program must end here (--help, bad flags).
std::optional<int> parseOptions(int argc, char** argv, Options& o) {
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
  return std::nullopt;
}

/// Valid scenes as messages (robot frame, identity pose) from the SocNav1 file; empty on failure
/// (the reason printed).
std::vector<comp::msg::KeyedScene_> loadScenes(const Options& o,
                                               const sngnn2d::SceneLimits& limits) {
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
    return {};
  }
  if (base.empty()) std::cerr << "soak_node: no valid scene in " << o.scenes << '\n';
  return base;
}

/// The node's flags: its YAML (written to `tmp`), domain, QoS file, threads, expiry.
std::vector<std::string> nodeArgs(const Options& o, const fs::path& tmp) {
  const fs::path yaml = tmp / "node.yaml";
  std::ofstream(yaml) << "qos: {participant: " << o.profile << "}\n"
                      << "status_period_s: 0.5\nlog_level: info\n";
  std::vector<std::string> args = {"--model",   o.model,
                                   "--config",  yaml.string(),
                                   "--domain",  std::to_string(o.domain),
                                   "--qos",     o.qos,
                                   "--threads", std::to_string(o.node_threads)};
  if (o.node_expiry_s >= 0) {
    args.push_back("--expiry");
    args.push_back(std::to_string(o.node_expiry_s));
  }
  return args;
}

/// "soak_r00", "soak_r01", ...
std::vector<std::string> robotIds(int robots) {
  std::vector<std::string> ids;
  for (int r = 0; r < robots; ++r) {
    std::ostringstream id;
    id << "soak_r" << std::setw(2) << std::setfill('0') << r;
    ids.push_back(id.str());
  }
  return ids;
}

/// The soak's DDS side: one CostMapClient for the whole fleet (scenes out with publish(), every
/// robot's maps into the ledger) and a Status reader. Declared so that children go before their
/// parents; stop() removes the endpoints (no callback runs after it).
struct Endpoints {
  Endpoints(const Options& o, Ledger& ledger) {
    comp::loadQosFile(o.qos);
    participant = comp::makeParticipant(o.domain, o.profile);
    // The node's defaults: real-time scenes and maps, reliable status.
    comp::CostMapClientOptions co;
    co.robot_id = "soak";  // not a robot of the load: every scene goes out with publish()
    co.all_robots = true;
    // Keyed endpoints hold one instance per robot id. Twice as many as robot ids: fastddsgen
    // 2.3's getKey left the bytes of a longer key in the 16-byte key hash, so the empty robot_id
    // of the invalid scenes could become one instance per robot id written before it.
    co.max_robot_ids = 2 * o.robots + 1;
    client = std::make_unique<comp::CostMapClient>(
        *participant, co,
        [&ledger](const comp::CostMapReply& r) { ledger.onMap(*r.message, nowNs()); });
    comp::registerType(*participant, fdds::TypeSupport(new comp::msg::Status_PubSubType()));
    subscriber = comp::makeSubscriber(*participant);
    status_topic = comp::makeTopic(*participant, "sngnn2d/status", comp::kStatusTypeName);
    fdds::DataReaderQos sq;
    if (subscriber->get_datareader_qos_from_profile("sngnn2d_reliable", sq) !=
        ReturnCode_t::RETCODE_OK) {
      throw sngnn2d::ConfigError("soak_node: profile sngnn2d_reliable not in " + o.qos);
    }
    status_reader = comp::makeReader(*subscriber, *status_topic, sq, &status_listener);
  }
  void stop() {
    client.reset();
    status_reader.reset();
  }

  StatusListener status_listener;
  comp::ParticipantPtr participant;
  std::unique_ptr<comp::CostMapClient> client;
  comp::SubscriberPtr subscriber;
  comp::TopicPtr status_topic;
  comp::ReaderPtr status_reader;
};

/// Both directions matched on both sides: our endpoints see the node's, and the node's Status
/// says its reader and writer see ours. Prints why not and returns false otherwise.
bool waitForMatch(Endpoints& e, soak::NodeProcess& node) {
  const bool matched = waitUntil(
      [&] {
        if (node.poll()) return true;
        const auto s = e.status_listener.last();
        return e.client->waitForNode(0ms) && e.status_listener.matched > 0 && s &&
               s->matched_scene_writers() > 0 && s->matched_map_readers() > 0;
      },
      30s);
  if (!matched || node.poll()) {
    std::cerr << "soak_node: no match with the node in 30 s (writer "
              << e.client->matchedSceneReaders() << ", map reader " << e.client->matchedMapWriters()
              << ", status reader " << e.status_listener.matched << ")"
              << (node.poll() ? ", node " + node.poll()->str() : std::string()) << "; its output:\n"
              << node.tail(30);
    return false;
  }
  return true;
}

/// The node's memory once a second (and once before the first scene: idle), in a thread of its
/// own from construction to stop(); notes when the node ends on its own.
class MemorySampler {
 public:
  MemorySampler(soak::NodeProcess& node, SteadyClock::time_point t0)
      : node_(node), idle_(soak::readProc(node.pid())), thread_([this, t0] { run(t0); }) {}
  ~MemorySampler() { stop(); }

  void stop() {
    sampling_ = false;
    if (thread_.joinable()) thread_.join();
  }
  bool nodeDied() const {
    std::lock_guard lock(mutex_);
    return died_.has_value();
  }
  std::optional<soak::ExitStatus> died() const {
    std::lock_guard lock(mutex_);
    return died_;
  }
  std::vector<soak::ProcSample> samples() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }
  const std::optional<soak::ProcSample>& idle() const { return idle_; }

 private:
  void run(SteadyClock::time_point t0) {
    auto next = t0;
    while (sampling_) {
      if (auto s = soak::readProc(node_.pid())) {
        s->t_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
        std::lock_guard lock(mutex_);
        samples_.push_back(*s);
      }
      if (auto e = node_.poll()) {
        std::lock_guard lock(mutex_);
        died_ = e;
        return;
      }
      next += 1s;
      while (sampling_ && SteadyClock::now() < next) std::this_thread::sleep_for(20ms);
    }
  }

  soak::NodeProcess& node_;
  std::optional<soak::ProcSample> idle_;
  mutable std::mutex mutex_;
  std::vector<soak::ProcSample> samples_;
  std::optional<soak::ExitStatus> died_;
  std::atomic<bool> sampling_{true};
  std::thread thread_;  // last: started once everything it uses exists
};

/// What the load step sent.
struct Load {
  std::uint64_t valid_sent = 0;
  std::uint64_t invalid_sent = 0;
  std::uint64_t write_failures = 0;
  std::map<std::string, std::uint64_t> invalid_by_kind;
  double published_for_s = 0.0;
  std::int64_t last_write_ns = 0;   // stamp of the last scene written
  std::int64_t second_half_ns = 0;  // wall clock at half of the duration
};

/// Every tick one scene per robot, stamped at its write, until the duration ends, Ctrl-C or the
/// node's death.
Load publishLoad(const Options& o, const std::vector<comp::msg::KeyedScene_>& base,
                 const std::vector<std::string>& robot_ids, const sngnn2d::SceneLimits& limits,
                 comp::CostMapClient& client, Ledger& ledger, const MemorySampler& sampler,
                 SteadyClock::time_point t0) {
  Load load;
  sngnn2d::Rng rng(o.seed);
  std::vector<std::uint32_t> seq(robot_ids.size(), 0);
  std::size_t next_kind = 0;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto publish_end = t0 + std::chrono::duration_cast<SteadyClock::duration>(
                                    std::chrono::duration<double>(o.duration_s));
  load.second_half_ns = nowNs() + static_cast<std::int64_t>(o.duration_s * 0.5e9);
  std::uint64_t tick = 0;
  for (auto next = t0; next < publish_end && !g_interrupted && !sampler.nodeDied();
       next += period) {
    std::this_thread::sleep_until(next);
    for (std::size_t r = 0; r < robot_ids.size(); ++r) {
      comp::msg::KeyedScene_ m = base[(tick + r) % base.size()];
      soak::jitter(m, rng.engine());
      m.robot_id(robot_ids[r]);
      m.sequence_number(++seq[r]);
      const bool invalid = rng.bernoulli(o.invalid_fraction);
      const char* kind_name = nullptr;
      if (invalid) {
        const soak::InvalidKind kind = soak::kInvalidKinds[next_kind++ % soak::kInvalidKindCount];
        soak::spoil(m, kind, limits);
        kind_name = soak::toString(kind);
      }
      m.header().stamp(comp::stampNow());
      const std::int64_t stamp = stampNs(m.header().stamp());
      ledger.record(r, seq[r], stamp, !invalid);
      try {
        client.publish(m);
        ++(invalid ? load.invalid_sent : load.valid_sent);
        if (kind_name) ++load.invalid_by_kind[kind_name];
        load.last_write_ns = stamp;
      } catch (const comp::DdsError&) {
        ++load.write_failures;
      }
    }
    ++tick;
  }
  load.published_for_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  return load;
}

/// The node's counters balance and two Status samples newer than the last scene agree (15 s at
/// most); the last Status sample seen.
std::optional<comp::msg::Status_> drainStatus(const StatusListener& status,
                                              std::int64_t last_write_ns) {
  std::optional<comp::msg::Status_> final_status;
  std::optional<comp::msg::Status_> previous;
  waitUntil(
      [&] {
        const auto s = status.last();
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
  return final_status;
}

/// Everything the promises and the report look at.
struct Run {
  // load
  std::uint64_t sent = 0, valid_sent = 0, invalid_sent = 0, write_failures = 0;
  std::map<std::string, std::uint64_t> invalid_by_kind;
  double published_for_s = 0.0;
  // node
  std::optional<comp::msg::Status_> final_status;
  std::uint64_t status_samples = 0;
  bool died_early = false;
  std::optional<soak::ExitStatus> exit_status;
  std::string node_output, node_log, node_tail;
  // maps
  std::uint64_t maps = 0;
  std::uint64_t transport_duplicates = 0;  // second deliveries of one DDS sample (client drops)
  MapAnomalies anomalies;
  std::vector<double> lat, lat2;  // all, second half [us]
  // memory
  std::optional<soak::ProcSample> idle, rss_start, rss_end;
  std::vector<soak::ProcSample> proc;
  std::uint64_t rss_max = 0, rss_max_after_warmup = 0;
  std::optional<double> slope;  // KiB/min over the second half
  double slope_window_s = 0.0;
  // set by checkPromises
  std::uint64_t lost = 0;
  double growth_kib = 0.0, growth_limit_kib = 0.0;
};

/// The RSS figures of the samples: start after the warm-up, end, maxima, second-half slope.
void memoryFigures(const Options& o, Run& run) {
  const double end_t = std::min(run.published_for_s, o.duration_s);
  std::vector<double> half_t, half_rss;
  for (const auto& s : run.proc) {
    run.rss_max = std::max(run.rss_max, s.vm_rss_kib);
    if (s.t_s >= o.warmup_s) {
      if (!run.rss_start) run.rss_start = s;
      run.rss_max_after_warmup = std::max(run.rss_max_after_warmup, s.vm_rss_kib);
    }
    if (s.t_s <= end_t + 0.5) run.rss_end = s;
    if (s.t_s >= end_t / 2 && s.t_s <= end_t + 0.5) {
      half_t.push_back(s.t_s / 60.0);
      half_rss.push_back(static_cast<double>(s.vm_rss_kib));
    }
  }
  run.slope = soak::leastSquaresSlope(half_t, half_rss);
  run.slope_window_s = half_t.empty() ? 0.0 : (half_t.back() - half_t.front()) * 60.0;
}

/// Every promise of README.md, checked against the run: failures and warnings into `verdict`.
void checkPromises(const Options& o, Run& run, Verdict& verdict) {
  if (run.died_early) {
    verdict.fail("the node ended during the soak: " + run.exit_status->str());
  } else if (!run.exit_status) {
    verdict.fail("the node did not exit within 30 s of SIGTERM");
  } else if (run.exit_status->signalled || run.exit_status->code != 0) {
    verdict.fail("the node's exit after SIGTERM: " + run.exit_status->str() +
                 ", expected exit code 0");
  }
  if (run.write_failures > 0) {
    verdict.warn(std::to_string(run.write_failures) + " write(s) refused by our own writer");
  }
  if (!run.final_status) {
    if (!run.died_early) verdict.fail("no Status sample from the node after the last scene");
  } else {
    const auto& s = *run.final_status;
    const std::uint64_t accounted = accountedFor(s);
    if (s.received() > run.sent) {
      verdict.fail("the node received " + std::to_string(s.received()) + " scenes, more than the " +
                   std::to_string(run.sent) + " sent (another writer on domain " +
                   std::to_string(o.domain) + "?)");
    } else {
      run.lost = run.sent - s.received();
    }
    if (accounted != s.received()) {
      verdict.fail(
          "published + dropped_stale + dropped_expired + rejected_invalid + "
          "write_failed = " +
          std::to_string(accounted) + " != received = " + std::to_string(s.received()) +
          ": scenes lost inside the node");
    }
    // A scene run.lost on the wire may have been an invalid one: the exact count is owed only when
    // nothing was run.lost; otherwise at most `run.lost` invalid scenes may be missing.
    if (s.rejected_invalid() > run.invalid_sent) {
      verdict.fail("rejected_invalid = " + std::to_string(s.rejected_invalid()) +
                   " > invalid scenes sent = " + std::to_string(run.invalid_sent) +
                   ": valid scenes were rejected (last_error: " + s.last_error() + ")");
    } else if (s.rejected_invalid() + run.lost < run.invalid_sent) {
      verdict.fail("rejected_invalid = " + std::to_string(s.rejected_invalid()) +
                   " < invalid scenes sent = " + std::to_string(run.invalid_sent) +
                   (run.lost ? " - " + std::to_string(run.lost) + " lost" : std::string()) +
                   ": invalid scenes were accepted");
    }
    if (run.lost > 0) {
      const double f =
          static_cast<double>(run.lost) / static_cast<double>(std::max<std::uint64_t>(run.sent, 1));
      const std::string text = std::to_string(run.lost) + " scene(s) (" + fixed(100.0 * f, 3) +
                               " %) sent but never received by the node (best-effort, keep-last-1 "
                               "reader: replaced or dropped in transport; the node counted " +
                               std::to_string(s.samples_lost()) + " as lost)";
      if (f > o.max_lost_fraction) {
        verdict.fail(text + ", above --max-lost-fraction " + fixed(o.max_lost_fraction, 4));
      } else {
        verdict.warn(text);
      }
    }
    if (run.maps > s.published()) {
      verdict.fail(std::to_string(run.maps) + " maps received, more than the " +
                   std::to_string(s.published()) + " the node published");
    } else if (run.maps < s.published()) {
      const double f = static_cast<double>(s.published() - run.maps) /
                       static_cast<double>(std::max<std::uint64_t>(s.published(), 1));
      const std::string text = std::to_string(s.published() - run.maps) + " map(s) (" +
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
    // The soak sends only samples the node can read: none may be unreadable or refused by a
    // resource limit on the way in (losses on the wire are judged above, with samples_lost).
    if (const std::uint64_t unread = s.undecodable() + s.representation_mismatch() +
                                     s.rejected_samples_limit() + s.rejected_instances_limit() +
                                     s.rejected_samples_per_instance_limit();
        unread > 0) {
      verdict.fail(std::to_string(unread) +
                   " scene(s) unreadable or refused before validation (undecodable " +
                   std::to_string(s.undecodable()) + ", representation_mismatch " +
                   std::to_string(s.representation_mismatch()) + ", resource limits " +
                   std::to_string(s.rejected_samples_limit() + s.rejected_instances_limit() +
                                  s.rejected_samples_per_instance_limit()) +
                   ")");
    }
    if (s.dropped_expired() > 0) {
      verdict.warn(std::to_string(s.dropped_expired()) +
                   " scene(s) expired in the node (older than its expiry when their turn came)");
    }
    if (s.incompatible_qos() > 0) {
      verdict.warn("the node reports " + std::to_string(s.incompatible_qos()) +
                   " incompatible-QoS event(s)");
    }
    if (const auto logged = finalCountsFromLog(run.node_output)) {
      const std::array<std::uint64_t, 5> st = {s.received(), s.published(), s.dropped_stale(),
                                               s.dropped_expired(), s.rejected_invalid()};
      if (*logged != st) {
        verdict.warn("the node's final log line differs from its last Status sample");
      }
    }
  }
  if (run.anomalies.total() > 0) {
    std::string text = std::to_string(run.anomalies.total()) + " map(s) not matching a scene sent:";
    for (const auto& e : run.anomalies.examples) text += "\n      " + e;
    verdict.fail(text);
  }
  run.growth_limit_kib = std::max(
      o.rss_growth_mib * 1024.0,
      run.rss_start ? o.rss_growth_percent / 100.0 * static_cast<double>(run.rss_start->vm_rss_kib)
                    : 0.0);
  if (run.rss_start && run.rss_end) {
    run.growth_kib = static_cast<double>(run.rss_end->vm_rss_kib) -
                     static_cast<double>(run.rss_start->vm_rss_kib);
    if (run.growth_kib > run.growth_limit_kib) {
      verdict.fail("node RSS grew by " + mib(run.growth_kib) + " between " +
                   fixed(run.rss_start->t_s, 0) + " s and " + fixed(run.rss_end->t_s, 0) +
                   " s, above the limit of " + mib(run.growth_limit_kib));
    }
  } else if (!run.died_early) {
    verdict.fail("no RSS sample after the warm-up");
  }
  if (run.slope && *run.slope > o.rss_slope_kib_per_min) {
    const std::string text = "node RSS slope over the second half " + fixed(*run.slope, 1) +
                             " KiB/min, above the limit of " + fixed(o.rss_slope_kib_per_min, 1) +
                             " KiB/min";
    if (run.slope_window_s >= o.slope_min_window_s) {
      verdict.fail(text);
    } else {
      verdict.warn(text + " (window " + fixed(run.slope_window_s, 0) + " s, shorter than " +
                   fixed(o.slope_min_window_s, 0) + " s: not conclusive)");
    }
  }
  if (run.rss_start && run.rss_end && run.rss_end->threads != run.rss_start->threads) {
    verdict.warn("node threads " + std::to_string(run.rss_start->threads) + " -> " +
                 std::to_string(run.rss_end->threads));
  }
  if (run.rss_start && run.rss_end && run.rss_end->open_fds > run.rss_start->open_fds + 8) {
    verdict.fail("node open file descriptors " + std::to_string(run.rss_start->open_fds) + " -> " +
                 std::to_string(run.rss_end->open_fds));
  }
}

/// Prints the report (and the node's last lines on failure), writes it as JSON with --report.
/// @return the exit code.
int report(const Options& o, const Run& run, const Verdict& verdict) {
  json j;
  j["config"] = {{"robots", o.robots},
                 {"rate_hz", o.rate_hz},
                 {"duration_s", o.duration_s},
                 {"published_for_s", run.published_for_s},
                 {"invalid_fraction", o.invalid_fraction},
                 {"warmup_s", o.warmup_s},
                 {"domain", o.domain},
                 {"model", o.model},
                 {"scenes", o.scenes},
                 {"profile", o.profile},
                 {"node_threads", o.node_threads},
                 {"seed", o.seed}};
  j["sent"] = {{"total", run.sent},
               {"valid", run.valid_sent},
               {"invalid", run.invalid_sent},
               {"invalid_by_kind", run.invalid_by_kind},
               {"write_failures", run.write_failures}};
  if (run.final_status) {
    const auto& s = *run.final_status;
    j["node_status"] = {
        {"received", s.received()},
        {"published", s.published()},
        {"dropped_stale", s.dropped_stale()},
        {"dropped_expired", s.dropped_expired()},
        {"rejected_invalid", s.rejected_invalid()},
        {"write_failed", s.write_failed()},
        {"samples_lost", s.samples_lost()},
        {"undecodable", s.undecodable()},
        {"representation_mismatch", s.representation_mismatch()},
        {"rejected_by_resource_limits", s.rejected_samples_limit() + s.rejected_instances_limit() +
                                            s.rejected_samples_per_instance_limit()},
        {"lost_before_node", run.lost},
        {"robots", s.robots()},
        {"incompatible_qos", s.incompatible_qos()},
        {"last_error", s.last_error()},
        {"latency_p50_us", s.latency_p50_us()},
        {"latency_p99_us", s.latency_p99_us()},
        {"latency_max_us", s.latency_max_us()},
        {"inference_p50_us", s.inference_p50_us()},
        {"inference_p99_us", s.inference_p99_us()},
        {"status_samples", run.status_samples}};
  }
  j["maps"] = {{"received", run.maps},
               {"transport_duplicates_dropped", run.transport_duplicates},
               {"anomalies",
                {{"unknown_robot", run.anomalies.unknown_robot},
                 {"unknown_sequence", run.anomalies.unknown_sequence},
                 {"for_invalid_scene", run.anomalies.for_invalid_scene},
                 {"stamp_mismatch", run.anomalies.stamp_mismatch},
                 {"duplicate", run.anomalies.duplicate},
                 {"out_of_order", run.anomalies.out_of_order},
                 {"bad_values", run.anomalies.bad_values},
                 {"malformed", run.anomalies.malformed},
                 {"examples", run.anomalies.examples}}}};
  j["latency_us"] = {{"count", run.lat.size()},
                     {"p50", soak::quantile(run.lat, 0.5)},
                     {"p90", soak::quantile(run.lat, 0.9)},
                     {"p99", soak::quantile(run.lat, 0.99)},
                     {"max", soak::quantile(run.lat, 1.0)},
                     {"second_half_p50", soak::quantile(run.lat2, 0.5)},
                     {"second_half_p99", soak::quantile(run.lat2, 0.99)}};
  auto procJson = [](const soak::ProcSample& s) {
    return json{{"t_s", s.t_s},
                {"vm_rss_kib", s.vm_rss_kib},
                {"rss_anon_kib", s.rss_anon_kib},
                {"rss_file_kib", s.rss_file_kib},
                {"rss_shmem_kib", s.rss_shmem_kib},
                {"threads", s.threads},
                {"open_fds", s.open_fds}};
  };
  j["rss"] = {{"growth_kib", run.growth_kib},
              {"growth_limit_kib", run.growth_limit_kib},
              {"max_kib", run.rss_max},
              {"max_after_warmup_kib", run.rss_max_after_warmup},
              {"slope_kib_per_min", run.slope ? json(*run.slope) : json(nullptr)},
              {"slope_window_s", run.slope_window_s},
              {"slope_limit_kib_per_min", o.rss_slope_kib_per_min},
              {"samples", run.proc.size()}};
  if (run.idle) j["rss"]["idle"] = procJson(*run.idle);
  if (run.rss_start) j["rss"]["start"] = procJson(*run.rss_start);
  if (run.rss_end) j["rss"]["end"] = procJson(*run.rss_end);
  if (!run.proc.empty()) j["rss"]["vm_hwm_kib"] = run.proc.back().vm_hwm_kib;
  j["node_exit"] = run.exit_status ? json(run.exit_status->str()) : json("did not exit");
  j["failures"] = verdict.failures;
  j["warnings"] = verdict.warnings;
  j["pass"] = verdict.failures.empty();

  std::ostringstream r;
  r << "\n== sngnn2d_node soak report ==\n"
    << "load          : " << o.robots << " robot(s) x " << o.rate_hz << " Hz, "
    << fixed(run.published_for_s, 1) << " s, invalid fraction " << o.invalid_fraction << ", node "
    << o.node_threads << " worker(s), domain " << o.domain << "\n"
    << "scenes sent   : " << run.sent << " (valid " << run.valid_sent << ", invalid "
    << run.invalid_sent;
  for (const auto& [k, n] : run.invalid_by_kind) r << "; " << k << " " << n;
  r << ")\n";
  if (run.final_status) {
    const auto& s = *run.final_status;
    r << "node status   : received " << s.received() << ", published " << s.published()
      << ", dropped_stale " << s.dropped_stale() << ", dropped_expired " << s.dropped_expired()
      << ", rejected_invalid " << s.rejected_invalid() << ", write_failed " << s.write_failed()
      << "; lost before the node " << run.lost << "\n"
      << "node latency  : arrival -> publication p50 " << ms(s.latency_p50_us()) << ", p99 "
      << ms(s.latency_p99_us()) << ", max " << ms(s.latency_max_us()) << "; engine p50 "
      << ms(s.inference_p50_us()) << ", p99 " << ms(s.inference_p99_us()) << " (last 1024 maps)\n";
  } else {
    r << "node status   : none after the last scene\n";
  }
  r << "maps received : " << run.maps << ", not matching a scene sent: " << run.anomalies.total()
    << "; DDS samples delivered twice (dropped by the client): " << run.transport_duplicates << "\n"
    << "latency       : stamp -> map arrival p50 " << ms(soak::quantile(run.lat, 0.5)) << ", p90 "
    << ms(soak::quantile(run.lat, 0.9)) << ", p99 " << ms(soak::quantile(run.lat, 0.99)) << ", max "
    << ms(soak::quantile(run.lat, 1.0)) << " (" << run.lat.size() << " maps); second half p50 "
    << ms(soak::quantile(run.lat2, 0.5)) << ", p99 " << ms(soak::quantile(run.lat2, 0.99)) << "\n";
  if (run.idle) r << "node RSS idle : " << mib(static_cast<double>(run.idle->vm_rss_kib)) << "\n";
  if (run.rss_start && run.rss_end) {
    r << "node RSS      : start " << mib(static_cast<double>(run.rss_start->vm_rss_kib))
      << " (t = " << fixed(run.rss_start->t_s, 0) << " s; anon "
      << mib(static_cast<double>(run.rss_start->rss_anon_kib)) << ", shmem "
      << mib(static_cast<double>(run.rss_start->rss_shmem_kib)) << "), end "
      << mib(static_cast<double>(run.rss_end->vm_rss_kib)) << " (t = " << fixed(run.rss_end->t_s, 0)
      << " s; anon " << mib(static_cast<double>(run.rss_end->rss_anon_kib)) << ", shmem "
      << mib(static_cast<double>(run.rss_end->rss_shmem_kib)) << "), growth "
      << fixed(run.growth_kib, 0) << " KiB (limit " << fixed(run.growth_limit_kib, 0) << " KiB)\n"
      << "              : max " << mib(static_cast<double>(run.rss_max)) << " (after warm-up "
      << mib(static_cast<double>(run.rss_max_after_warmup)) << "), slope over the second half "
      << (run.slope ? fixed(*run.slope, 1) : std::string("n/a")) << " KiB/min (limit "
      << fixed(o.rss_slope_kib_per_min, 1) << ", window " << fixed(run.slope_window_s, 0)
      << " s); threads " << run.rss_start->threads << " -> " << run.rss_end->threads << ", fds "
      << run.rss_start->open_fds << " -> " << run.rss_end->open_fds << "\n";
  }
  r << "node exit     : "
    << (run.exit_status ? run.exit_status->str() : std::string("did not exit"))
    << (run.died_early ? " (during the soak)" : " (after SIGTERM)") << "\n";
  for (const auto& w : verdict.warnings) r << "WARNING: " << w << "\n";
  for (const auto& f : verdict.failures) r << "FAILED: " << f << "\n";
  r << "result        : " << (verdict.failures.empty() ? "PASS" : "FAIL") << " ("
    << verdict.failures.size() << " failure(s), " << verdict.warnings.size() << " warning(s))\n";
  std::cout << r.str();
  if (!verdict.failures.empty()) {
    std::cout << "-- last lines of the node's output (" << run.node_log << ") --\n"
              << run.node_tail;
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

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const auto exit_code = parseOptions(argc, argv, o)) return *exit_code;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::signal(SIGPIPE, SIG_IGN);

  const sngnn2d::SceneLimits limits = comp::ComponentConfig{}.limits;  // the node's defaults
  const std::vector<comp::msg::KeyedScene_> base = loadScenes(o, limits);
  if (base.empty()) return kExitSetup;

  const fs::path tmp = fs::temp_directory_path() / ("sngnn2d_soak_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{tmp};
  const fs::path node_log = o.node_log.empty() ? tmp / "node.log" : fs::path(o.node_log);

  std::cout << "soak_node: " << o.robots << " robot(s) x " << o.rate_hz << " Hz for "
            << o.duration_s << " s, invalid fraction " << o.invalid_fraction << ", domain "
            << o.domain << ", model " << o.model << std::endl;

  // The node.
  soak::NodeProcess node(o.node_exe, nodeArgs(o, tmp), node_log);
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

  // Our endpoints, matched with the node's.
  const std::vector<std::string> robot_ids = robotIds(o.robots);
  Ledger ledger(robot_ids);
  std::unique_ptr<Endpoints> endpoints;
  try {
    endpoints = std::make_unique<Endpoints>(o, ledger);
  } catch (const std::exception& e) {
    std::cerr << "soak_node: " << e.what() << '\n';
    return kExitSetup;
  }
  if (!waitForMatch(*endpoints, node)) return kExitBroken;

  // The load, with the memory sampler running.
  Verdict verdict;
  const auto t0 = SteadyClock::now();
  MemorySampler sampler(node, t0);
  const Load load =
      publishLoad(o, base, robot_ids, limits, *endpoints->client, ledger, sampler, t0);
  sampler.stop();
  if (g_interrupted) verdict.warn("interrupted after " + fixed(load.published_for_s, 1) + " s");

  // Drain, then stop the node: SIGTERM, exit 0 expected.
  Run run;
  run.died_early = sampler.nodeDied();
  if (!run.died_early) {
    run.final_status = drainStatus(endpoints->status_listener, load.last_write_ns);
  }
  std::this_thread::sleep_for(200ms);  // the last maps in flight (best effort, no ack to wait for)
  run.exit_status = sampler.died();
  if (!run.died_early) {
    node.signal(SIGTERM);
    run.exit_status = node.wait(30s);
  }
  run.status_samples = endpoints->status_listener.count();
  const std::uint64_t malformed = endpoints->client->malformed();
  run.transport_duplicates = endpoints->client->duplicates();
  endpoints->stop();  // no callback runs while we report

  // Figures, promises, report.
  run.valid_sent = load.valid_sent;
  run.invalid_sent = load.invalid_sent;
  run.sent = load.valid_sent + load.invalid_sent;
  run.write_failures = load.write_failures;
  run.invalid_by_kind = load.invalid_by_kind;
  run.published_for_s = load.published_for_s;
  run.maps = ledger.maps();
  run.anomalies = ledger.anomalies(malformed);
  run.lat = ledger.latencies();
  run.lat2 = ledger.latencies(load.second_half_ns);
  run.idle = sampler.idle();
  run.proc = sampler.samples();
  run.node_output = node.output();
  run.node_log = node.log().string();
  run.node_tail = node.tail(30);
  memoryFigures(o, run);
  checkPromises(o, run, verdict);
  return report(o, run, verdict);
}
