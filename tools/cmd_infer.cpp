// `sngnn2d infer`: one map per scene of a SocNav1 JSON-lines file.
//
//   sngnn2d infer --model FILE --scenes FILE.jsonl --out DIR [--format png|pgm16|npy] [--rollout]
//
// --rollout: the rollout baseline of a static model (EngineOptions::rollout, docs/dynamics.md).
// Files are named after the scene's identifier, every character other than letters, digits,
// '.', '-' and '_' turned into '_' (so spaces become '_'); a scene without identifier is named
// after its line number; a name already used in this run gets "_line<N>" appended.
//   png    colour heat map of the cost (1 - acceptability) with the scene drawn on top
//   pgm16  16-bit PGM of the acceptability (0 = unacceptable, 65535 = fine)
//   npy    the model's raw float32 73 x 73 acceptability, row-major in the engine's cell order
// A scene that fails to parse or validate is reported on stderr with its line number and
// skipped; the exit status is 1 if any scene failed, 2 if the model or input could not be read.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sngnn2d/adapters/image_files.hpp"
#include "sngnn2d/adapters/render.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/socnav1.hpp"

namespace sngnn2d::cli {
namespace {

struct InferArgs {
  std::string model;
  std::string scenes;
  std::string out;
  std::string format = "png";
  bool rollout = false;
};

std::string fileStem(const Scene& scene, std::size_t line, std::set<std::string>& used) {
  std::string name = scene.identifier;
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '-' || c == '_';
    if (!ok) c = '_';
  }
  if (name.empty() || name == "." || name == "..") name = "line" + std::to_string(line);
  if (!used.insert(name).second) {
    name += "_line" + std::to_string(line);
    used.insert(name);
  }
  return name;
}

int runInfer(const InferArgs& args) {
  std::unique_ptr<Engine> engine;
  try {
    EngineOptions options;
    options.log = [](LogLevel level, const std::string& message) {
      if (level >= LogLevel::Warning) std::cerr << "sngnn2d infer: warning: " << message << "\n";
    };
    if (args.rollout) options.rollout = PredictionOptions{};
    engine = std::make_unique<Engine>(loadModel(args.model), options);
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d infer: cannot load --model: " << e.what() << "\n";
    return kExitModelError;
  }
  if (engine->header().kind != ModelKind::Map2D) {
    std::cerr << "sngnn2d infer: --model " << args.model << " is a "
              << toString(engine->header().kind) << " model; infer needs a 2d model\n";
    return kExitModelError;
  }
  std::vector<SocNav1Record> records;
  try {
    records = readSocNav1File(args.scenes);
    std::filesystem::create_directories(args.out);
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d infer: " << e.what() << "\n";
    return kExitUsage;
  }
  std::set<std::string> used;
  std::vector<double> latencies_us;
  std::size_t failed = 0;
  MapF map(kMapSize, kMapSize);
  for (const SocNav1Record& rec : records) {
    if (!rec.scene) {
      std::cerr << args.scenes << ":" << rec.line_number << ": skipped: " << rec.error << "\n";
      ++failed;
      continue;
    }
    try {
      InferTiming timing;
      const auto t0 = std::chrono::steady_clock::now();
      engine->infer(*rec.scene, map, &timing);
      latencies_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      const std::filesystem::path stem =
          std::filesystem::path(args.out) / fileStem(*rec.scene, rec.line_number, used);
      if (args.format == "png") {
        const MapF cost = (1.0f - map.array()).matrix();
        adapters::renderScenePng(cost, adapters::ValueKind::Cost, &*rec.scene,
                                 stem.string() + ".png");
      } else if (args.format == "pgm16") {
        adapters::writePgm16(map, stem.string() + ".pgm");
      } else {
        adapters::writeNpy(map, stem.string() + ".npy");
      }
    } catch (const std::exception& e) {
      std::cerr << args.scenes << ":" << rec.line_number << ": skipped: " << e.what() << "\n";
      ++failed;
    }
  }
  std::cout << "sngnn2d infer: " << latencies_us.size() << " maps written to " << args.out << " ("
            << args.format << "), " << failed << " scenes failed\n";
  if (!latencies_us.empty()) {
    std::vector<double> sorted = latencies_us;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0;
    for (double v : sorted) sum += v;
    std::cout << "per-map latency (validate + graph + forward, one thread): mean "
              << sum / sorted.size() / 1000.0 << " ms, median "
              << sorted[sorted.size() / 2] / 1000.0 << " ms, max " << sorted.back() / 1000.0
              << " ms\n";
  }
  if (!engine->header().trained) {
    std::cout << "NOTE: the model is UNTRAINED (random weights): these maps are not human-aware.\n";
  }
  return failed == 0 ? kExitOk : kExitSomeFailed;
}

}  // namespace

void registerInfer(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<InferArgs>();
  CLI::App* cmd = app.add_subcommand("infer", "Render one human-aware map per scene of a file");
  cmd->add_option("--model", args->model, "Model file (a 2d model)")->required();
  cmd->add_option("--scenes", args->scenes, "Scenes, SocNav1 JSON lines")->required();
  cmd->add_option("--out", args->out, "Output folder (created if missing)")->required();
  cmd->add_option("--format", args->format, "png (cost heat map with the scene), pgm16, npy")
      ->check(CLI::IsMember({"png", "pgm16", "npy"}));
  cmd->add_flag("--rollout", args->rollout,
                "The rollout baseline of a static 2d model: K passes on the people's "
                "constant-velocity futures (docs/dynamics.md)");
  cmd->callback([args, &exit_code] { exit_code = runInfer(*args); });
}

}  // namespace sngnn2d::cli
