// `sngnn2d bootstrap`: the 2D training set, sampled from a 1D model (training::runBootstrap,
// training/bootstrap.hpp).
//
//   sngnn2d bootstrap --model FILE --scenes FILE.jsonl --out DIR [--shard-size N]
//                     [--threads N] [--batch N]
//                     [--dynamic [--horizon-times T0,T1,...] [--tau S]
//                      [--heading-min-speed V] [--wall-margin M]]
//
// --dynamic labels each scene with the dynamic teacher (training/teacher.hpp, docs/dynamics.md)
// instead of its static map; index.json records the teacher settings and a resume must give the
// same ones.
// Scene k of the input goes to shard k / shard-size. Shards already in DIR that read back whole
// (magic, CRC, count) are kept, so a killed run resumes where it stopped; DIR/index.json (format
// tag "sngnn2d-bootstrap-1", checked on resume) is rewritten after every shard. Progress with an
// ETA goes to stderr every few seconds.
// Exit status (base/exit_codes.hpp): 0 done; 1 some scenes failed to parse or validate (reported
// and left out); 2 unusable options or input (scenes file, a folder of another format or other
// settings); 3 the model file does not load or is not a 1d model; 4 writing a shard or the index
// failed.
#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/training/bootstrap.hpp"

namespace sngnn2d::cli {
namespace {

struct BootstrapArgs {
  std::string model;
  std::string scenes;
  std::string out;
  std::size_t shard_size = 256;
  int threads = 0;  // all cores
  int batch = 1024;
  bool dynamic = false;
  training::TeacherOptions teacher;
};

int runBootstrapCommand(const BootstrapArgs& args) {
  training::BootstrapJob job;
  try {
    job.model = loadModel(args.model);
    if (job.model.header.kind != ModelKind::Score1D) {
      throw ModelFileError("'" + args.model + "' is a " + toString(job.model.header.kind) +
                           " model; --model must be a 1d model");
    }
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d bootstrap: " << e.what() << "\n";
    return kExitModelError;
  }
  if (!job.model.header.trained) {
    std::cerr << "sngnn2d bootstrap: warning: the 1d model is UNTRAINED; the maps will be noise\n";
  }
  job.scenes_file = args.scenes;
  job.out_dir = args.out;
  job.shard_size = args.shard_size;
  job.threads = args.threads;
  job.batch = args.batch;
  if (args.dynamic) job.teacher = args.teacher;
  auto last_report = std::chrono::steady_clock::now();
  const auto progress = [&](const training::BootstrapProgress& p) {
    using Kind = training::BootstrapProgress::Kind;
    if (p.kind == Kind::ShardRedone || p.kind == Kind::SceneSkipped) {
      std::cerr << (p.kind == Kind::ShardRedone ? "sngnn2d bootstrap: " : "") << p.message << "\n";
    } else if (p.kind == Kind::Resuming) {
      std::cerr << "sngnn2d bootstrap: resuming, " << p.resumed << " of " << p.total
                << " scenes already done\n";
    } else if (const auto now = std::chrono::steady_clock::now();
               now - last_report > std::chrono::seconds(5) || p.done() == p.total) {
      last_report = now;
      const double rate = p.scenesPerSecond(), eta = p.etaSeconds();
      const double maps_per_s = static_cast<double>(p.maps) / std::max(p.seconds, 1e-9);
      std::cerr << "bootstrap: " << p.done() << "/" << p.total << " scenes, " << rate
                << " scenes/s (" << maps_per_s << " sampled maps/s, " << maps_per_s * kMapCells
                << " 1D queries/s), ETA " << static_cast<int>(eta / 60) << " min "
                << static_cast<int>(eta) % 60 << " s\n";
    }
  };
  try {
    const training::BootstrapResult r = training::runBootstrap(job, progress);
    std::cout << "sngnn2d bootstrap: " << r.sampled << " scenes sampled in " << r.seconds
              << " s on " << r.threads << " threads ("
              << static_cast<double>(r.sampled) / std::max(r.seconds, 1e-9) << " maps/s; " << r.maps
              << " sampled maps, " << static_cast<double>(r.maps) / std::max(r.seconds, 1e-9)
              << "/s), " << (job.teacher ? "dynamic teacher, " : "") << r.resumed << " resumed, "
              << r.failed << " failed; " << r.index.string() << "\n";
    return r.failed == 0 ? kExitOk : kExitSomeFailed;
  } catch (const FileError& e) {
    std::cerr << "sngnn2d bootstrap: " << e.what() << "\n";
    return kExitRuntimeError;
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d bootstrap: " << e.what() << "\n";
    return kExitUsage;
  }
}

}  // namespace

void registerBootstrap(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<BootstrapArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bootstrap",
      "Sample 73x73 acceptability maps from a 1d model. Exit status: 0 done, 1 some scenes "
      "failed (left out), 2 unusable options or input, 3 unusable model, 4 write failure");
  cmd->add_option("--model", args->model, "SNGNN-1D model file")->required();
  cmd->add_option("--scenes", args->scenes, "Scenes, SocNav1 JSON lines")->required();
  cmd->add_option("--out", args->out, "Output folder: shards and index.json")->required();
  cmd->add_option("--shard-size", args->shard_size, "Scenes per shard");
  cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)");
  cmd->add_option("--batch", args->batch, "Shifted scenes per forward pass");
  CLI::Option* dynamic = cmd->add_flag(
      "--dynamic", args->dynamic,
      "Label each scene with the dynamic teacher (constant-velocity predictions of the people, "
      "docs/dynamics.md) instead of its static map");
  cmd->add_option("--horizon-times", args->teacher.times_s,
                  "With --dynamic: prediction times [s], comma-separated, strictly increasing, "
                  "the first 0 (default 0,0.5,1,1.5,2)")
      ->delimiter(',')
      ->needs(dynamic);
  cmd->add_option("--tau", args->teacher.tau_s,
                  "With --dynamic: time constant of the discount exp(-t / tau) [s] (default 1.5)")
      ->needs(dynamic);
  cmd->add_option("--heading-min-speed", args->teacher.heading_min_speed_mps,
                  "With --dynamic: above this speed [m/s] a walker faces where it goes "
                  "(default 0.1)")
      ->needs(dynamic);
  cmd->add_option("--wall-margin", args->teacher.wall_margin_m,
                  "With --dynamic: a walker stops this far from a wall [m] (default 0.2)")
      ->needs(dynamic);
  cmd->callback([args, &exit_code] { exit_code = runBootstrapCommand(*args); });
}

}  // namespace sngnn2d::cli
