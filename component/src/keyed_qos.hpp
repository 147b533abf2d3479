// Private to the component library: sizing the QoS of endpoints on keyed topics.
#pragma once

#include <algorithm>
#include <fastdds/dds/core/policy/QosPolicies.hpp>

namespace sngnn2d::component::detail {

/// `qos` with room for `instances` keyed instances (robot ids): Fast DDS's default is 10, the
/// shipped profiles say 64. Keep-last histories get max_samples_per_instance = depth, max_samples
/// = instances * that; allocated_samples (the initial pool) is never above max_samples. Fast DDS
/// 2.9 never frees a writer's instance, not even on unregister_instance: for a writer this is the
/// number of distinct robot ids it can write in its life.
template <typename Qos>
Qos sizedForInstances(Qos qos, int instances) {
  auto& limits = qos.resource_limits();
  limits.max_instances = instances;
  if (qos.history().kind == eprosima::fastdds::dds::KEEP_LAST_HISTORY_QOS) {
    limits.max_samples_per_instance = std::max(1, qos.history().depth);
  }
  if (limits.max_samples_per_instance > 0) {
    limits.max_samples = instances * limits.max_samples_per_instance;
  }
  limits.allocated_samples = std::min(limits.allocated_samples, limits.max_samples);
  return qos;
}

}  // namespace sngnn2d::component::detail
