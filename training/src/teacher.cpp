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
  predictScenes(scene, options_, predicted_);
  maps_.resize(predicted_.size());
  for (std::size_t k = 0; k < predicted_.size(); ++k) {
    const std::size_t same = firstWithSameHumans(predicted_, k);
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
