// `sngnn2d bootstrap`: the 2D training set, sampled from a 1D model (training/bootstrap.hpp).
//
//   sngnn2d bootstrap --model FILE --scenes FILE.jsonl --out DIR [--shard-size N]
//                     [--threads N] [--batch N]
//
// Scene k of the input goes to shard k / shard-size. Shards already in DIR that read back whole
// (magic, CRC, count) are kept, so a killed run resumes where it stopped; DIR/index.json is
// rewritten after every shard. Progress with an ETA goes to stderr every few seconds.
// Exit status: 0 done, 1 some scenes failed validation (reported and left out), 2 bad input.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"

namespace sngnn2d::cli {
namespace {

struct BootstrapArgs {
  std::string model;
  std::string scenes;
  std::string out;
  std::size_t shard_size = 256;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int batch = 1024;
};

int runBootstrap(const BootstrapArgs& args) {
  using Clock = std::chrono::steady_clock;
  Model model;
  std::vector<SocNav1Record> records;
  try {
    model = loadModel(args.model);
    if (model.header.kind != ModelKind::Score1D) throw std::runtime_error("--model must be a 1d model");
    if (!model.header.trained) {
      std::cerr
          << "sngnn2d bootstrap: warning: the 1d model is UNTRAINED; the maps will be noise\n";
    }
    records = readSocNav1File(args.scenes);
    std::filesystem::create_directories(args.out);
    if (args.shard_size < 1 || args.threads < 1 || args.batch < 1) {
      throw std::runtime_error("--shard-size, --threads and --batch must be >= 1");
    }
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d bootstrap: " << e.what() << "\n";
    return 2;
  }
  const std::filesystem::path dir(args.out);
  const std::size_t n = records.size();
  const std::size_t shards = (n + args.shard_size - 1) / args.shard_size;
  std::vector<std::size_t> shard_counts(shards, 0);
  std::vector<bool> done(shards, false);
  std::size_t resumed_scenes = 0;
  for (std::size_t k = 0; k < shards; ++k) {
    const auto path = dir / training::shardName(k);
    if (!std::filesystem::exists(path)) continue;
    try {
      shard_counts[k] = training::readShard(path).size();
      done[k] = true;
      resumed_scenes += std::min(args.shard_size, n - k * args.shard_size);
    } catch (const std::exception& e) {
      std::cerr << "sngnn2d bootstrap: redoing " << path << ": " << e.what() << "\n";
    }
  }
  if (resumed_scenes > 0) {
    std::cerr << "sngnn2d bootstrap: resuming, " << resumed_scenes << " of " << n
              << " scenes already done\n";
  }
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::size_t processed = 0, failed = 0;
  const auto start = Clock::now();
  auto last_report = start;
  const auto writeIndex = [&] {  // called with the mutex held
    nlohmann::json index;
    index["format"] = "sngnn2d-bootstrap-1";
    index["scenes_file"] = args.scenes;
    index["model"] = model.header.name + " " + model.header.version;
    index["num_scenes"] = n;
    index["shard_size"] = args.shard_size;
    index["shards"] = nlohmann::json::array();
    for (std::size_t k = 0; k < shards; ++k) {
      if (done[k])
        index["shards"].push_back({{"file", training::shardName(k)}, {"count", shard_counts[k]}});
    }
    const auto tmp = dir / "index.json.tmp";
    std::ofstream(tmp) << index.dump(1) << "\n";
    std::filesystem::rename(tmp, dir / "index.json");
  };
  const auto worker = [&] {
    training::MapSampler sampler(model, args.batch);
    for (std::size_t k; (k = next.fetch_add(1)) < shards;) {
      if (done[k]) continue;
      std::vector<training::BootstrapSample> samples;
      const std::size_t first = k * args.shard_size, last = std::min(n, first + args.shard_size);
      std::size_t bad = 0;
      for (std::size_t i = first; i < last; ++i) {
        const SocNav1Record& rec = records[i];
        try {
          if (!rec.scene) throw std::runtime_error(rec.error);
          training::BootstrapSample s;
          s.scene_index = static_cast<std::uint32_t>(i);
          s.scene = *rec.scene;
          sampler.sample(s.scene, s.map);
          samples.push_back(std::move(s));
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          std::cerr << args.scenes << ":" << rec.line_number << ": skipped: " << e.what() << "\n";
          ++bad;
        }
      }
      training::writeShard(dir / training::shardName(k), samples);
      std::lock_guard<std::mutex> lock(mutex);
      done[k] = true;
      shard_counts[k] = samples.size();
      processed += last - first;
      failed += bad;
      writeIndex();
      const auto now = Clock::now();
      if (now - last_report > std::chrono::seconds(5) || processed + resumed_scenes == n) {
        last_report = now;
        const double secs = std::chrono::duration<double>(now - start).count();
        const double rate = processed / std::max(secs, 1e-9);
        const double eta = (n - processed - resumed_scenes) / std::max(rate, 1e-9);
        std::cerr << "bootstrap: " << processed + resumed_scenes << "/" << n << " scenes, " << rate
                  << " scenes/s (" << rate * kMapCells << " 1D queries/s), ETA "
                  << static_cast<int>(eta / 60) << " min " << static_cast<int>(eta) % 60 << " s\n";
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < args.threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  {
    std::lock_guard<std::mutex> lock(mutex);
    writeIndex();
  }
  const double secs = std::chrono::duration<double>(Clock::now() - start).count();
  std::cout << "sngnn2d bootstrap: " << processed << " scenes sampled in " << secs << " s on "
            << args.threads << " threads (" << processed / std::max(secs, 1e-9) << " maps/s), "
            << resumed_scenes << " resumed, " << failed << " failed; " << dir << "/index.json\n";
  return failed == 0 ? 0 : 1;
}

}  // namespace

void registerBootstrap(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<BootstrapArgs>();
  CLI::App* cmd =
      app.add_subcommand("bootstrap", "Sample 73x73 acceptability maps from a 1d model");
  cmd->add_option("--model", args->model, "SNGNN-1D model file")->required();
  cmd->add_option("--scenes", args->scenes, "Scenes, SocNav1 JSON lines")->required();
  cmd->add_option("--out", args->out, "Output folder: shards and index.json")->required();
  cmd->add_option("--shard-size", args->shard_size, "Scenes per shard");
  cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)");
  cmd->add_option("--batch", args->batch, "Shifted scenes per forward pass");
  cmd->callback([args, &exit_code] { exit_code = runBootstrap(*args); });
}

}  // namespace sngnn2d::cli
