// Datasets from files, and the figures a trained model is judged by, computed with the engine
// (the deployed path, not the trainer's network). `sngnn2d train-1d`/`train-2d` report these
// figures at the end of a run and `sngnn2d eval` prints them; the README and the model card
// quote them.
//
//   const Engine engine(loadModel("runs/2d/best.model"));
//   const EvalResult r = evaluate(engine, bootstrapDataset("bs/test"));
//   // r.metric == EvalMetric::MapMse, r.mse: mean over maps of the per-map MSE over 5329 cells
//
// ## The figures (targets are acceptability in [0, 1]: SocNav1 score / 100, or a bootstrap map)
// - ScoreMse: a 1d model on rated scenes: mean over scenes of (score(scene) - target)^2.
// - CentrePixelMse: a 2d model on rated scenes: the same with the map's centre pixel (the robot's
//   own cell (kCentreCell, kCentreCell)) as the score, as the paper's table of SocNav1 results.
// - MapMse: a 2d model on a bootstrapped set: mean over maps of the mean over cells of
//   (map - target)^2; EvalResult::centre_pixel_mse is the centre cell's alone.
// Errors are taken in double from the float outputs and float targets.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/training/fit.hpp"

namespace sngnn2d::training {

/// A SocNav1 file read as a 1d dataset, and how many of its lines were left out.
struct SocNav1Dataset {
  Dataset data;
  std::size_t skipped = 0;  ///< lines that do not parse, have no score or fail checkScene()
  /// One message per skipped line: "<file>:<line>: <why>".
  std::vector<std::string> skipped_lines;
};

/// The rated scenes of a SocNav1 JSON-lines file: targets score / 100 (as float), in file order.
/// `mirror` puts the left-right mirrored scene (SocNav1's own augmentation, same target) right
/// after each scene. `limit` > 0 keeps the first `limit` usable scenes (before mirroring).
/// @throws std::runtime_error when the file cannot be opened.
SocNav1Dataset socnavDataset(const std::filesystem::path& file, bool mirror = false,
                             std::size_t limit = 0);

/// A bootstrap folder (readBootstrapSet) as a 2d dataset, in shard order; `limit` > 0 keeps the
/// first `limit` samples. `mirror` puts the left-right mirrored sample right after each one:
/// mirrorLeftRight() of the scene (positions, headings, velocities, room) and the map with its
/// columns reversed (appendMirroredMap).
/// @throws as readBootstrapSet (BootstrapFormatError, BootstrapError, FileError).
Dataset bootstrapDataset(const std::filesystem::path& dir, std::size_t limit = 0,
                         bool mirror = false);

/// Appends the left-right mirror of a kMapSize x kMapSize map (engine cell order) to `out`:
/// value (r, c) of the mirror is map(r, kMapSize - 1 - c), the cell at -y.
void appendMirroredMap(const float* map, std::vector<float>& out);

/// Which figure evaluate() computed (see the top of this file).
enum class EvalMetric { ScoreMse, CentrePixelMse, MapMse };

/// The names `sngnn2d eval` prints: "score_mse_vs_human_score",
/// "centre_pixel_mse_vs_human_score", "map_mse".
std::string toString(EvalMetric metric);

/// What evaluate() measured.
struct EvalResult {
  EvalMetric metric = EvalMetric::ScoreMse;
  std::size_t n = 0;               ///< scenes evaluated
  double mse = 0.0;                ///< the metric's figure (0 when n = 0)
  double centre_pixel_mse = 0.0;   ///< MapMse only: the centre cell's MSE
  double seconds_per_scene = 0.0;  ///< mean wall time of one engine call [s]
};

/// Runs the engine on every scene of `data` and computes the figure that fits the model and the
/// data: ScoreMse (1d model, score targets), CentrePixelMse (2d model, score targets) or MapMse
/// (2d model, map targets). An empty dataset gives n = 0 and zeros.
/// @throws ConfigError when the targets do not match the scenes in number, or a 1d model is
///         given map targets; InvalidSceneError when a scene fails the engine's validation.
EvalResult evaluate(const Engine& engine, const Dataset& data);

/// evaluate(engine, data).mse: what the trainers report as train_mse and dev_mse.
/// @throws as evaluate().
double engineMse(const Engine& engine, const Dataset& data);

}  // namespace sngnn2d::training
