// `sngnn2d eval`: a JSON object of metrics for a model on a dataset, computed with the engine
// (the deployed path; training::evaluate, training/eval.hpp).
//
//   sngnn2d eval --model FILE --data FILE.jsonl|DIR [--rollout]
//
// --rollout evaluates the rollout baseline of a static 2d model (EngineOptions::rollout, the
// default prediction times and discount of docs/dynamics.md) instead of the model alone.
// - 1d model on SocNav1 JSON lines with scores: MSE of the score against score / 100.
// - 2d model on SocNav1 JSON lines with scores: MSE of the centre pixel (the robot's own cell,
//   (36, 36)) against score / 100, as the paper's Table of SocNav1 results.
// - 2d model on a bootstrap folder: MSE over every cell of every map, and the centre pixel's.
// Also the inference time per scene.
// Exit status (base/exit_codes.hpp): 0 done; 1 done, but some SocNav1 lines were left out (no
// score, or the scene does not parse or validate; counted in "skipped"); 2 the data cannot be
// read or holds a scene the engine rejects; 3 the model file does not load, or is a 1d model
// given a bootstrap folder.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/training/eval.hpp"

namespace sngnn2d::cli {
namespace {

struct EvalArgs {
  std::string model;
  std::string data;
  bool rollout = false;
};

int runEval(const EvalArgs& a) {
  std::optional<Engine> engine;
  try {
    EngineOptions options;
    if (a.rollout) options.rollout = PredictionOptions{};
    engine.emplace(loadModel(a.model), std::move(options));
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d eval: " << e.what() << "\n";
    return kExitModelError;
  }
  const bool folder = std::filesystem::is_directory(a.data);
  if (folder && engine->header().kind != ModelKind::Map2D) {
    std::cerr << "sngnn2d eval: a bootstrap folder needs a 2d model; '" << a.model
              << "' is a 1d model\n";
    return kExitModelError;
  }
  training::Dataset data;
  std::optional<std::size_t> skipped;  // SocNav1 files only
  try {
    if (folder) {
      data = training::bootstrapDataset(a.data);
    } else {
      training::SocNav1Dataset d = training::socnavDataset(a.data);
      for (const std::string& line : d.skipped_lines) std::cerr << line << ": skipped\n";
      data = std::move(d.data);
      skipped = d.skipped;
    }
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d eval: " << e.what() << "\n";
    return kExitUsage;
  }
  training::EvalResult r;
  try {
    r = training::evaluate(*engine, data);  // the model fits the data (checked above)
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d eval: " << e.what() << "\n";
    return kExitUsage;
  }
  nlohmann::json out = {{"model", a.model},
                        {"model_name", engine->header().name},
                        {"model_version", engine->header().version},
                        {"graph_schema", engine->header().graph_schema},
                        {"rollout", a.rollout},
                        {"trained", engine->header().trained},
                        {"data", a.data},
                        {"metric", training::toString(r.metric)},
                        {"mse", r.mse},
                        {"n", r.n},
                        {"seconds_per_scene", r.seconds_per_scene}};
  if (r.metric == training::EvalMetric::MapMse) out["centre_pixel_mse"] = r.centre_pixel_mse;
  if (skipped) out["skipped"] = *skipped;
  std::cout << out.dump(2) << "\n";
  return skipped.value_or(0) == 0 ? kExitOk : kExitSomeFailed;
}

}  // namespace

void registerEval(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Print a JSON object of metrics for a model. Exit status: 0 done, 1 some lines skipped, "
      "2 unreadable data, 3 unusable model");
  cmd->add_option("--model", a->model, "Model file (1d or 2d)")->required();
  cmd->add_option("--data", a->data, "SocNav1 JSON lines with scores, or a bootstrap folder")
      ->required();
  cmd->add_flag("--rollout", a->rollout,
                "Evaluate the rollout baseline of a static 2d model (docs/dynamics.md)");
  cmd->callback([a, &exit_code] { exit_code = runEval(*a); });
}

}  // namespace sngnn2d::cli
