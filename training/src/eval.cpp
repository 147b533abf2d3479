// Datasets from files and the engine's figures on them (eval.hpp).
#include "sngnn2d/training/eval.hpp"

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/types.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::training {

SocNav1Dataset socnavDataset(const std::filesystem::path& file, bool mirror, std::size_t limit) {
  SocNav1Dataset out;
  Dataset& d = out.data;
  for (const SocNav1Record& rec : readSocNav1File(file)) {
    if (limit && d.scenes.size() >= limit * (mirror ? 2 : 1)) break;
    std::optional<std::string> problem;
    if (!rec.scene) {
      problem = rec.error;
    } else if (!rec.scene->score) {
      problem = "no score";
    } else {
      problem = checkScene(*rec.scene);
    }
    if (problem) {
      ++out.skipped;
      out.skipped_lines.push_back(file.string() + ":" + std::to_string(rec.line_number) + ": " +
                                  *problem);
      continue;
    }
    d.scenes.push_back(*rec.scene);
    d.scores.push_back(static_cast<float>(*rec.scene->score / 100.0));
    if (mirror) {
      d.scenes.push_back(mirrorLeftRight(*rec.scene));
      d.scores.push_back(d.scores.back());
    }
  }
  return out;
}

Dataset bootstrapDataset(const std::filesystem::path& dir, std::size_t limit, bool mirror) {
  Dataset d;
  std::vector<BootstrapSample> samples = readBootstrapSet(dir);
  if (limit && samples.size() > limit) samples.resize(limit);
  d.maps.reserve(samples.size() * kMapCells * (mirror ? 2 : 1));
  for (BootstrapSample& s : samples) {
    const float* map = s.map.data();
    d.maps.insert(d.maps.end(), map, map + kMapCells);
    if (mirror) {
      d.scenes.push_back(s.scene);
      d.scenes.push_back(mirrorLeftRight(s.scene));
      appendMirroredMap(map, d.maps);
    } else {
      d.scenes.push_back(std::move(s.scene));
    }
  }
  return d;
}

void appendMirroredMap(const float* map, std::vector<float>& out) {
  // y -> -y: column c (y = 4 - c s) goes to column kMapSize - 1 - c (docs/conventions.md).
  for (int r = 0; r < kMapSize; ++r) {
    const float* row = map + static_cast<std::size_t>(r) * kMapSize;
    for (int c = kMapSize - 1; c >= 0; --c) out.push_back(row[c]);
  }
}

std::string toString(EvalMetric metric) {
  switch (metric) {
    case EvalMetric::ScoreMse:
      return "score_mse_vs_human_score";
    case EvalMetric::CentrePixelMse:
      return "centre_pixel_mse_vs_human_score";
    case EvalMetric::MapMse:
      return "map_mse";
  }
  return "score_mse_vs_human_score";
}

EvalResult evaluate(const Engine& engine, const Dataset& data) {
  const std::size_t n = data.size();
  const bool maps = data.isMap();
  if (maps ? data.maps.size() != n * kMapCells : data.scores.size() != n) {
    throw ConfigError(
        "evaluate: " + std::to_string(n) + " scenes but " +
        std::to_string(maps ? data.maps.size() : data.scores.size()) +
        (maps ? " map values (expected " + std::to_string(n * kMapCells) + ")" : " scores"));
  }
  const bool two_d = engine.header().kind == ModelKind::Map2D;
  if (maps && !two_d) {
    throw ConfigError("evaluate: model '" + engine.header().name +
                      "' is a 1d model; map targets (a bootstrap folder) need a 2d model");
  }
  EvalResult r;
  r.metric = maps ? EvalMetric::MapMse : two_d ? EvalMetric::CentrePixelMse : EvalMetric::ScoreMse;
  r.n = n;
  if (n == 0) return r;
  using Clock = std::chrono::steady_clock;
  double sum = 0.0, centre_sum = 0.0, seconds = 0.0;
  MapF map;
  for (std::size_t i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    float y = 0.0f;
    if (two_d) {
      engine.infer(data.scenes[i], map);
      y = map(kCentreCell, kCentreCell);
    } else {
      y = engine.score(data.scenes[i]);
    }
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    if (maps) {
      const float* target = data.maps.data() + i * kMapCells;
      const Eigen::Map<const Eigen::ArrayXf> t(target, kMapCells);
      const Eigen::Map<const Eigen::ArrayXf> out(map.data(), kMapCells);
      sum += (out - t).square().cast<double>().mean();
      const double e = static_cast<double>(y) - target[kCentreCell * kMapSize + kCentreCell];
      centre_sum += e * e;
    } else {
      const double e = static_cast<double>(y) - static_cast<double>(data.scores[i]);
      sum += e * e;
    }
  }
  const double count = static_cast<double>(n);
  r.mse = sum / count;
  r.centre_pixel_mse = maps ? centre_sum / count : 0.0;
  r.seconds_per_scene = seconds / count;
  return r;
}

double engineMse(const Engine& engine, const Dataset& data) {
  return evaluate(engine, data).mse;
}

}  // namespace sngnn2d::training
