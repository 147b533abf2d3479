// The dynamic teacher (teacher.hpp): SNGNN-1D sampled on each predicted scene of motion.hpp.
// docs/dynamics.md explains the choices.
#include "sngnn2d/training/teacher.hpp"

#include <utility>

#include "sngnn2d/training/bootstrap.hpp"

namespace sngnn2d::training {

// ---- DynamicTeacher ---------------------------------------------------------------------------

DynamicTeacher::DynamicTeacher(const Model& model_1d, TeacherOptions options, int batch,
                               SceneLimits limits)
    : options_(std::move(options)),
      limits_(limits),
      sampler_(std::make_unique<MapSampler>(model_1d, batch, limits)) {
  options_.validate();
}

DynamicTeacher::~DynamicTeacher() = default;
DynamicTeacher::DynamicTeacher(DynamicTeacher&&) noexcept = default;
DynamicTeacher& DynamicTeacher::operator=(DynamicTeacher&&) noexcept = default;

void DynamicTeacher::label(const Scene& scene, MapF& out) {
  validateScene(scene, limits_);
  const std::size_t k_times = options_.times_s.size();
  predicted_.resize(k_times);
  maps_.resize(k_times);
  for (std::size_t k = 0; k < k_times; ++k) {
    predicted_[k] = predictScene(scene, options_.times_s[k], options_);
    std::size_t same = k;  // the objects and the room never move: compare the humans
    for (std::size_t j = 0; j < k && same == k; ++j) {
      if (sameHumans(predicted_[j], predicted_[k])) same = j;
    }
    if (same < k) {
      maps_[k] = maps_[same];
    } else {
      sampler_->sample(predicted_[k], maps_[k]);
      ++samples_taken_;
    }
  }
  combinePredictedMaps(maps_, options_, out);
}

MapF DynamicTeacher::label(const Scene& scene) {
  MapF out(kMapSize, kMapSize);
  label(scene, out);
  return out;
}

}  // namespace sngnn2d::training
