// `sngnn2d eval`: a JSON object of metrics for a model on a dataset, computed with the engine
// (the deployed path).
//
//   sngnn2d eval --model FILE --data FILE.jsonl|DIR
//
// - 1d model on SocNav1 JSON lines with scores: MSE of the score against score / 100.
// - 2d model on SocNav1 JSON lines with scores: MSE of the centre pixel (the robot's own cell,
//   (36, 36)) against score / 100, as the paper's Table of SocNav1 results.
// - 2d model on a bootstrap folder: MSE over every cell of every map, and the centre pixel's.
// Also the inference time per scene. Exit status 2 when the model or data cannot be read.
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"

namespace sngnn2d::cli {
namespace {

struct EvalArgs {
  std::string model;
  std::string data;
};

int runEval(const EvalArgs& a) {
  try {
    const Engine engine(loadModel(a.model));
    const bool two_d = engine.header().kind == ModelKind::Map2D;
    nlohmann::json out = {{"model", a.model},
                          {"model_name", engine.header().name},
                          {"model_version", engine.header().version},
                          {"trained", engine.header().trained},
                          {"data", a.data}};
    double sum = 0.0, centre_sum = 0.0, infer_s = 0.0;
    std::size_t n = 0, skipped = 0;
    MapF map;
    const auto timed = [&](auto&& f) {
      const auto t0 = std::chrono::steady_clock::now();
      f();
      infer_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    if (std::filesystem::is_directory(a.data)) {
      if (!two_d) throw std::runtime_error("a bootstrap folder needs a 2d model");
      for (const auto& s : training::readBootstrapSet(a.data)) {
        timed([&] { engine.infer(s.scene, map); });
        sum += (map - s.map).array().square().cast<double>().mean();
        const double e = map(kCentreCell, kCentreCell) - s.map(kCentreCell, kCentreCell);
        centre_sum += e * e;
        ++n;
      }
      out["metric"] = "map_mse";
      out["mse"] = sum / std::max<std::size_t>(n, 1);
      out["centre_pixel_mse"] = centre_sum / std::max<std::size_t>(n, 1);
    } else {
      for (const SocNav1Record& rec : readSocNav1File(a.data)) {
        if (!rec.scene || !rec.scene->score || checkScene(*rec.scene)) {
          ++skipped;
          continue;
        }
        float y = 0.0f;
        timed([&] {
          if (two_d) {
            engine.infer(*rec.scene, map);
            y = map(kCentreCell, kCentreCell);
          } else {
            y = engine.score(*rec.scene);
          }
        });
        const double e = y - *rec.scene->score / 100.0;
        sum += e * e;
        ++n;
      }
      out["metric"] = two_d ? "centre_pixel_mse_vs_human_score" : "score_mse_vs_human_score";
      out["mse"] = sum / std::max<std::size_t>(n, 1);
      out["skipped"] = skipped;
    }
    out["n"] = n;
    out["seconds_per_scene"] = infer_s / std::max<std::size_t>(n, 1);
    std::cout << out.dump(2) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d eval: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void registerEval(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Print a JSON object of metrics for a model");
  cmd->add_option("--model", a->model, "Model file (1d or 2d)")->required();
  cmd->add_option("--data", a->data, "SocNav1 JSON lines with scores, or a bootstrap folder")
      ->required();
  cmd->callback([a, &exit_code] { exit_code = runEval(*a); });
}

}  // namespace sngnn2d::cli
