// End-to-end latency of the component on loopback: from a scene's write in this process to its
// map's arrival here, with sngnn2d_node answering in another process. Median and p99 at 10, 30
// and 100 Hz, shared memory (plus UDP, Fast DDS picks shared memory on one host) against UDP
// only, and the share of that time spent in the engine (graph + forward, as the map reports it)
// against the middleware and the node's queueing.
//
//   bench_component [--benchmark_filter=...]
//   SNGNN2D_NODE=/path/to/sngnn2d_node  (default: ../component/sngnn2d_node beside this binary)
//   SNGNN2D_BENCH_SECONDS=3             (measured time per case)
//   SNGNN2D_BENCH_DOMAIN=61             (first domain: case k runs on domain + k)
//   SNGNN2D_BENCH_QOS=sngnn2d_reliable  (data_writer / data_reader profile of scenes and maps: a
//                                        shipped one or one of bench/bench_qos.xml)
//   SNGNN2D_BENCH_CPUS=B,N              (pin this process to CPU B and the node to CPU N; unset:
//                                        no pinning, the scheduler places both)
//
// Each case starts its own node process on its own domain (61..66), 127.0.0.1 only. Counters:
// p50_us, p99_us (end to end), engine_us (median engine time), engine_share (engine_us / p50),
// overhead_us (median of end to end minus engine, per map), lost (scenes without a map). The model
// is random (initRandomModel): the figures measure the plumbing and the network's cost, not its
// quality.
//
// After the table, one breakdown per case (median and p99 of each stage, per map, in us), from
// clocks both processes share (CLOCK_MONOTONIC here; the scene's stamp and the map's timing
// fields, which use the wall clock, are converted with one offset measured at the start):
//   send         the client's send() call: Scene -> message, serialisation, the write
//   to_engine    scene stamp -> engine start in the node (transport, the node's listener:
//                deserialisation, conversion, validation, queueing; the worker's wake-up)
//   engine       validation + graph + forward pass, as the map reports it
//   to_reader    engine end -> the map taken by the client's reader (cost = 1 - acceptability,
//                the message filled and written, transport, take and deserialisation, the
//                client's conversion to a map)
//   to_callback  -> the benchmark's callback (the client's bookkeeping)
// The stages add up to end to end up to the clocks' resolution (the stamp is taken inside send).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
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
  double seconds = 3.0;                  ///< measured time per case
  int domain = 61;                       ///< case k runs on domain + k
  std::string qos = "sngnn2d_reliable";  ///< writer and reader profile of both topics
  int bench_cpu = -1, node_cpu = -1;     ///< CPUs to pin to, -1: none
  fs::path node;                         ///< sngnn2d_node
  fs::path dir;                          ///< temporary files
};

// Pins the calling thread (and the threads and processes it starts later) to one CPU.
void pinTo(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  sched_setaffinity(0, sizeof(set), &set);
}

const BenchConfig& config() {
  static const BenchConfig c = [] {
    BenchConfig b;
    if (const char* s = std::getenv("SNGNN2D_BENCH_SECONDS")) b.seconds = std::atof(s);
    if (const char* d = std::getenv("SNGNN2D_BENCH_DOMAIN")) b.domain = std::atoi(d);
    if (const char* q = std::getenv("SNGNN2D_BENCH_QOS")) b.qos = q;
    if (const char* c = std::getenv("SNGNN2D_BENCH_CPUS")) {
      if (std::sscanf(c, "%d,%d", &b.bench_cpu, &b.node_cpu) != 2) b.bench_cpu = b.node_cpu = -1;
    }
    if (b.bench_cpu >= 0) pinTo(b.bench_cpu);  // before any DDS thread exists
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
    comp::loadQosFile(SNGNN2D_BENCH_QOS_XML);  // bench/bench_qos.xml: SNGNN2D_BENCH_QOS variants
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
                        << ", scene_reader: " << config().qos
                        << ", costmap_writer: " << config().qos << "}\n"
                        << "log_level: warning\nscene_expiry_s: 0\nstatus_period_s: 0\n"
                        << "qos_files: [" << comp::shippedQosFile().string() << ", "
                        << SNGNN2D_BENCH_QOS_XML << "]\n";
    std::vector<std::string> args = {config().node.string(),
                                     "--model",
                                     (config().dir / "bench.model").string(),
                                     "--config",
                                     yaml.string(),
                                     "--domain",
                                     std::to_string(domain)};
    const int node_cpu = config().node_cpu;
    pid_ = fork();
    if (pid_ == 0) {
      if (node_cpu >= 0) pinTo(node_cpu);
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
    double engine_us;     ///< graph + forward, as the map reports it
    double scene_age_us;  ///< the node's: engine end minus the scene's stamp (wall clock)
    double latency_us;    ///< the client's: map taken minus the scene's stamp (wall clock)
    double stamp_us;      ///< the scene's stamp (wall clock) [us since the epoch]
  };
  void add(const comp::CostMapReply& r) {
    const auto at = Clock::now();
    const auto& t = r.message->timing();
    const auto& st = r.message->header().stamp();
    std::lock_guard lock(mutex_);
    arrivals_[r.sequence_number] = {at, t.graph_us() + t.inference_us(), t.scene_age_us(),
                                    r.latency_us, st.sec() * 1e6 + st.nanosec() * 1e-3};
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

double threadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Wall clock minus steady clock [us], the smallest of a few readings (the one least delayed).
double wallMinusSteadyUs() {
  double best = 0.0, best_gap = 1e18;
  for (int i = 0; i < 16; ++i) {
    const auto s0 = Clock::now();
    const auto w = std::chrono::system_clock::now();
    const auto s1 = Clock::now();
    const double gap = std::chrono::duration<double, std::micro>(s1 - s0).count();
    if (gap < best_gap) {
      best_gap = gap;
      const double mid =
          std::chrono::duration<double, std::micro>((s0 + (s1 - s0) / 2).time_since_epoch())
              .count();
      best = std::chrono::duration<double, std::micro>(w.time_since_epoch()).count() - mid;
    }
  }
  return best;
}

// The per-stage breakdown of every case, printed after the benchmark table.
std::vector<std::string>& breakdowns() {
  static std::vector<std::string> lines;
  return lines;
}

// Args: rate [Hz], transport (0 shared memory + UDP, 1 UDP only).
void BM_EndToEnd(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0));
  const bool udp_only = state.range(1) == 1;
  const std::string profile =
      udp_only ? "sngnn2d_participant_localhost_udp" : "sngnn2d_participant_localhost";
  const int domain = config().domain + static_cast<int>(state.range(2));
  const BenchConfig& cfg = config();
  Node node(domain, profile);

  comp::ParticipantPtr participant = comp::makeParticipant(domain, profile);
  Arrivals arrivals;
  comp::CostMapClientOptions options;
  options.robot_id = "bench";
  options.scene_writer_profile = cfg.qos;  // the node's profiles (Node above)
  options.costmap_reader_profile = cfg.qos;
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
  struct Sent {
    Clock::time_point at, returned;
    double cpu_us;  ///< thread CPU time of the send() call
  };
  std::map<std::uint32_t, Sent> sent;
  const double wall_offset_us = wallMinusSteadyUs();
  for (auto _ : state) {
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
    auto next = Clock::now();
    for (std::uint32_t i = 0; i < count; ++i) {
      const auto at = Clock::now();
      const double cpu0 = threadCpuUs();
      try {
        const std::uint32_t seq = client->send(scene);
        sent[seq] = {at, Clock::now(), threadCpuUs() - cpu0};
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
  const auto us = [](Clock::duration d) {
    return std::chrono::duration<double, std::micro>(d).count();
  };
  std::vector<double> e2e, engine, overhead;
  std::map<std::string, std::vector<double>> stages;
  // SNGNN2D_BENCH_TRACE=FILE: one line per map (sequence number, send start, send end, arrival
  // on the steady clock [us], engine [us], map taken by the client's reader [us after send start])
  // to join with a node's own stage timestamps.
  std::FILE* trace = nullptr;
  if (const char* path = std::getenv("SNGNN2D_BENCH_TRACE")) trace = std::fopen(path, "a");
  const char* const order[] = {"send",   "send_cpu",  "to_engine",
                               "engine", "to_reader", "to_callback"};
  for (const auto& [s, t] : sent) {
    auto it = arrived.find(s);
    if (it == arrived.end()) continue;
    const Arrivals::Arrival& a = it->second;
    const double total = us(a.at - t.at);
    e2e.push_back(total);
    engine.push_back(a.engine_us);
    overhead.push_back(total - a.engine_us);
    // The stamp on the steady clock, relative to the send() call's start.
    const double stamp = a.stamp_us - wall_offset_us - us(t.at.time_since_epoch());
    stages["send"].push_back(us(t.returned - t.at));
    stages["send_cpu"].push_back(t.cpu_us);
    stages["to_engine"].push_back(stamp + a.scene_age_us - a.engine_us);
    stages["engine"].push_back(a.engine_us);
    stages["to_reader"].push_back(a.latency_us - a.scene_age_us);
    stages["to_callback"].push_back(total - stamp - a.latency_us);
    if (trace) {
      std::fprintf(trace, "B %u %.1f %.1f %.1f %.1f %.1f\n", s, us(t.at.time_since_epoch()),
                   us(t.returned.time_since_epoch()), us(a.at.time_since_epoch()), a.engine_us,
                   stamp + a.latency_us);
    }
  }
  if (trace) std::fclose(trace);
  const double p50 = quantile(e2e, 0.5);
  state.counters["p50_us"] = p50;
  state.counters["p99_us"] = quantile(e2e, 0.99);
  state.counters["engine_us"] = quantile(engine, 0.5);
  state.counters["engine_share"] = p50 > 0 ? quantile(engine, 0.5) / p50 : 0.0;
  state.counters["overhead_us"] = quantile(overhead, 0.5);
  state.counters["lost"] = static_cast<double>(count - e2e.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(e2e.size()));
  std::ostringstream line;
  line.setf(std::ios::fixed);
  line.precision(0);
  line << "breakdown " << rate << " Hz " << (udp_only ? "udp    " : "shm+udp") << " (us, p50/p99):";
  for (const char* k : order) {
    line << " " << k << " " << quantile(stages[k], 0.5) << "/" << quantile(stages[k], 0.99);
  }
  line << " | end to end " << p50 << "/" << quantile(e2e, 0.99) << ", overhead "
       << quantile(overhead, 0.5) << "/" << quantile(overhead, 0.99) << ", " << e2e.size()
       << " maps";
  breakdowns().push_back(line.str());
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

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (const std::string& line : breakdowns()) std::cout << line << "\n";
  return 0;
}
