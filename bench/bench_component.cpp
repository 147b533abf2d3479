// End-to-end latency of the component on loopback: from a scene's write in this process to its
// map's arrival here, with sngnn2d_node answering in another process. Median and p99 at 10, 30
// and 100 Hz, shared memory (plus UDP, Fast DDS picks shared memory on one host) against UDP
// only, and the share of that time spent in the engine (graph + forward, as the map reports it)
// against the middleware and the node's queueing.
//
//   bench_component [--benchmark_filter=...]
//   SNGNN2D_NODE=/path/to/sngnn2d_node  (default: ../component/sngnn2d_node beside this binary)
//   SNGNN2D_BENCH_SECONDS=3             (measured time per case)
//
// Each case starts its own node process on its own domain (61..66), 127.0.0.1 only. Counters:
// p50_us, p99_us (end to end), engine_us (median engine time), engine_share (engine_us / p50),
// lost (scenes without a map). The model is random (initRandomModel): the figures measure the
// plumbing and the network's cost, not its quality.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "sngnn2d/component/costmap_client.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/model.hpp"

namespace {

namespace comp = sngnn2d::component;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BenchConfig {
  double seconds = 3.0;  ///< measured time per case
  fs::path node;         ///< sngnn2d_node
  fs::path dir;          ///< temporary files
};

const BenchConfig& config() {
  static const BenchConfig c = [] {
    BenchConfig b;
    if (const char* s = std::getenv("SNGNN2D_BENCH_SECONDS")) b.seconds = std::atof(s);
    if (const char* n = std::getenv("SNGNN2D_NODE")) {
      b.node = n;
    } else {
      b.node = fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "component" /
               "sngnn2d_node";
    }
    b.dir = fs::temp_directory_path() / ("sngnn2d_bench_" + std::to_string(::getpid()));
    fs::create_directories(b.dir);
    sngnn2d::saveModel(sngnn2d::initRandomModel({}, 42), b.dir / "bench.model");
    comp::loadQosFile(comp::shippedQosFile());
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(config().dir, ec);
    });
    return b;
  }();
  return c;
}

// sngnn2d_node in a child process, stopped with SIGTERM.
class Node {
 public:
  Node(int domain, const std::string& participant_profile) {
    const fs::path yaml = config().dir / ("node_" + std::to_string(domain) + ".yaml");
    std::ofstream(yaml) << "qos: {participant: " << participant_profile
                        << ", scene_reader: sngnn2d_reliable, costmap_writer: sngnn2d_reliable}\n"
                        << "log_level: warning\nscene_expiry_s: 0\nstatus_period_s: 0\n";
    std::vector<std::string> args = {config().node.string(),
                                     "--model",
                                     (config().dir / "bench.model").string(),
                                     "--config",
                                     yaml.string(),
                                     "--domain",
                                     std::to_string(domain)};
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open("/dev/null", O_WRONLY);
      dup2(fd, 1);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Node() {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }

 private:
  pid_t pid_ = -1;
};

// Arrival times of maps by sequence number, with the engine time each map reports (fed by the
// client's callback).
class Arrivals {
 public:
  struct Arrival {
    Clock::time_point at;
    double engine_us;
  };
  void add(const comp::CostMapReply& r) {
    const auto& t = r.message->timing();
    std::lock_guard lock(mutex_);
    arrivals_[r.sequence_number] = {Clock::now(), t.graph_us() + t.inference_us()};
  }
  std::map<std::uint32_t, Arrival> all() const {
    std::lock_guard lock(mutex_);
    return arrivals_;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return arrivals_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::uint32_t, Arrival> arrivals_;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

// Args: rate [Hz], transport (0 shared memory + UDP, 1 UDP only).
void BM_EndToEnd(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0));
  const bool udp_only = state.range(1) == 1;
  const std::string profile =
      udp_only ? "sngnn2d_participant_localhost_udp" : "sngnn2d_participant_localhost";
  const int domain = 61 + static_cast<int>(state.range(2));
  const BenchConfig& cfg = config();
  Node node(domain, profile);

  comp::ParticipantPtr participant = comp::makeParticipant(domain, profile);
  Arrivals arrivals;
  comp::CostMapClientOptions options;
  options.robot_id = "bench";
  options.scene_writer_profile = "sngnn2d_reliable";  // the node's profiles (Node above)
  options.costmap_reader_profile = "sngnn2d_reliable";
  options.reply_timeout_s = 0.1;  // warm-up: a scene every 100 ms for up to 20 s
  options.attempts = 200;
  auto client = std::make_unique<comp::CostMapClient>(
      *participant, options, [&](const comp::CostMapReply& r) { arrivals.add(r); });

  // Matched both ways: a map arrives for a warm-up scene (also warms the engine's workspace).
  sngnn2d::Scene scene;
  scene.humans = {{1, 1.5, 0.5, M_PI, 0, 0}, {2, 1.5, -0.5, 0, 0, 0}, {3, -2, 1, 1.5, 0, 0}};
  scene.room = {{-3.5, -3.5}, {3.5, -3.5}, {3.5, 3.5}, {-3.5, 3.5}};
  scene.interactions = {{1, 2}};
  if (!client->request(scene)) {
    state.SkipWithError("no map arrived: is sngnn2d_node built (SNGNN2D_NODE)?");
    return;
  }
  const std::size_t warm_maps = arrivals.size();
  const auto count = static_cast<std::uint32_t>(std::max(1.0, rate * cfg.seconds));
  std::map<std::uint32_t, Clock::time_point> sent;
  for (auto _ : state) {
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
    auto next = Clock::now();
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto at = Clock::now();
      try {
        sent[client->send(scene)] = at;
      } catch (const comp::DdsError&) {
        // refused by our writer: counted as lost below (never sent, never answered)
      }
      next += period;
      std::this_thread::sleep_until(next);
    }
    const auto drain_end = Clock::now() + std::chrono::seconds(2);
    while (arrivals.size() < count + warm_maps && Clock::now() < drain_end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    state.SetIterationTime(cfg.seconds);
  }
  client.reset();  // no callback from here on
  const auto arrived = arrivals.all();
  std::vector<double> e2e, engine;
  for (const auto& [s, t] : sent) {
    auto it = arrived.find(s);
    if (it == arrived.end()) continue;
    e2e.push_back(std::chrono::duration<double, std::micro>(it->second.at - t).count());
    engine.push_back(it->second.engine_us);
  }
  const double p50 = quantile(e2e, 0.5);
  state.counters["p50_us"] = p50;
  state.counters["p99_us"] = quantile(e2e, 0.99);
  state.counters["engine_us"] = quantile(engine, 0.5);
  state.counters["engine_share"] = p50 > 0 ? quantile(engine, 0.5) / p50 : 0.0;
  state.counters["lost"] = static_cast<double>(count - e2e.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(e2e.size()));
  state.SetLabel(udp_only ? "udp" : "shm+udp");
}

// rate, transport, domain offset
BENCHMARK(BM_EndToEnd)
    ->Args({10, 0, 0})
    ->Args({10, 1, 1})
    ->Args({30, 0, 2})
    ->Args({30, 1, 3})
    ->Args({100, 0, 4})
    ->Args({100, 1, 5})
    ->ArgNames({"hz", "udp", "case"})
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
