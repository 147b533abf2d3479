// The dynamic teacher: acceptability maps for scenes with moving people, made from the static
// SNGNN-1D without any new human ratings (issue 14, docs/dynamics.md).
//
// The teacher predicts the scenes S_t of a scene under constant velocity and folds their maps
// into one with the rule of motion.hpp (which the engine's rollout baseline shares):
//   label(x) = 1 - max_t w(t) (1 - A_t(x)),   w(t) = exp(-t / tau_s)
// where A_t(x) is MapSampler's map of S_t (the static bootstrap: cell x = SNGNN-1D's
// acceptability of S_t seen from a robot standing at x). When no human moves every S_t equals
// S0, and the label is bit for bit MapSampler::sample(S0): today's static label.
//
// What the label encodes: constant-velocity motion plus SNGNN-1D's static comfort of each
// predicted moment, discounted with time. It is not a human judgement of motion (SocNav1 rated
// static scenes only).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "sngnn2d/model.hpp"
#include "sngnn2d/motion.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/types.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::training {

class MapSampler;  // bootstrap.hpp (which includes this header for BootstrapJob::teacher)

/// The teacher's settings: those of the prediction (motion.hpp, with the reasons for each
/// default). A bootstrap folder records them.
using TeacherOptions = sngnn2d::PredictionOptions;

/// Labels scenes with the teacher. Not thread-safe: one per thread (it owns a MapSampler).
class DynamicTeacher {
 public:
  /// @param model_1d  the SNGNN-1D the maps are sampled from
  /// @param batch     shifted scenes per forward pass (MapSampler)
  /// @throws ConfigError when `options` are unusable, the model is not a 1d model or batch < 1.
  explicit DynamicTeacher(const Model& model_1d, TeacherOptions options = {}, int batch = 1024,
                          SceneLimits limits = {});
  ~DynamicTeacher();
  DynamicTeacher(DynamicTeacher&&) noexcept;
  DynamicTeacher& operator=(DynamicTeacher&&) noexcept;

  /// The dynamic acceptability label of `scene` (kMapSize x kMapSize, engine cell order).
  /// Predicted scenes equal to an earlier one (standing people, a group stopped at a wall) are
  /// not sampled again.
  /// @throws InvalidSceneError when the scene (or a predicted scene) fails validation.
  void label(const Scene& scene, MapF& out);
  MapF label(const Scene& scene);

  const TeacherOptions& options() const { return options_; }
  /// MapSampler calls made so far (the cost: each is 5329 SNGNN-1D queries).
  std::size_t samplesTaken() const { return samples_taken_; }

 private:
  TeacherOptions options_;
  SceneLimits limits_;
  std::unique_ptr<MapSampler> sampler_;
  std::vector<Scene> predicted_;
  std::vector<MapF> maps_;
  std::size_t samples_taken_ = 0;
};

}  // namespace sngnn2d::training
