// Component: the counters (status()) and the Status topic (every status_period_s and on request,
// after a rejection or an incompatible-QoS event). Matched writers and readers are the
// current_count of each entity's latest matched-status event, summed: what is matched now, not a
// running total of changes.
#include "component_impl.hpp"

namespace sngnn2d::component {

void Component::Impl::requestStatus() {
  {
    std::lock_guard lock(status_mutex_);
    status_requested_ = true;
  }
  status_cv_.notify_all();
}

void Component::Impl::statusLoop() {
  const auto period = std::chrono::duration<double>(config_.status_period_s);
  std::unique_lock lock(status_mutex_);
  while (!stopping_) {
    if (config_.status_period_s > 0) {
      status_cv_.wait_for(lock, period, [&] { return stopping_ || status_requested_; });
    } else {
      status_cv_.wait(lock, [&] { return stopping_ || status_requested_; });
    }
    if (stopping_) break;
    status_requested_ = false;
    lock.unlock();
    try {
      publishStatus();
    } catch (const std::exception& e) {
      logger_->error(std::string("status: ") + e.what());
    }
    lock.lock();
  }
}

void Component::Impl::publishStatus() {
  if (!status_writer_) return;
  const StatusSnapshot s = snapshot();
  msg::Status_ m;
  m.header().stamp(stampNow());
  m.header().frame_id(config_.robot_frame);
  m.node_name(config_.node_name);
  m.received(s.received);
  m.published(s.published);
  m.dropped_stale(s.dropped_stale);
  m.dropped_expired(s.dropped_expired);
  m.rejected_invalid(s.rejected_invalid);
  m.last_error(s.last_error);
  m.last_error_robot_id(s.last_error_robot_id);
  m.robots(s.robots);
  m.incompatible_qos(s.incompatible_qos);
  m.matched_scene_writers(s.matched_scene_writers);
  m.matched_map_readers(s.matched_map_readers);
  m.latency_p50_us(s.latency_p50_us);
  m.latency_p90_us(s.latency_p90_us);
  m.latency_p99_us(s.latency_p99_us);
  m.latency_max_us(s.latency_max_us);
  m.inference_p50_us(s.inference_p50_us);
  m.inference_p99_us(s.inference_p99_us);
  m.write_failed(s.write_failed);
  status_writer_->write(&m);
}

void Component::Impl::onMatched(std::unordered_map<const void*, std::int32_t>& matches,
                                const void* entity, std::int32_t current_count) {
  std::lock_guard lock(match_mutex_);
  matches[entity] = std::max<std::int32_t>(0, current_count);
}

StatusSnapshot Component::Impl::snapshot() const {
  StatusSnapshot s;
  s.received = received_;
  s.published = published_;
  s.dropped_stale = dropped_stale_;
  s.dropped_expired = dropped_expired_;
  s.rejected_invalid = rejected_invalid_;
  {
    std::lock_guard lock(error_mutex_);
    s.last_error = last_error_;
    s.last_error_robot_id = last_error_robot_;
  }
  s.robots = static_cast<std::uint32_t>(queue_.robots());
  s.incompatible_qos = incompatible_qos_;
  {
    const auto sum = [](const std::unordered_map<const void*, std::int32_t>& matches) {
      std::uint32_t n = 0;
      for (const auto& [entity, count] : matches) n += static_cast<std::uint32_t>(count);
      return n;
    };
    std::lock_guard lock(match_mutex_);
    s.matched_scene_writers = sum(scene_writer_matches_);
    s.matched_map_readers = sum(map_reader_matches_);
  }
  s.latency_p50_us = latency_.quantile(0.5);
  s.latency_p90_us = latency_.quantile(0.9);
  s.latency_p99_us = latency_.quantile(0.99);
  s.latency_max_us = latency_.max();
  s.inference_p50_us = inference_.quantile(0.5);
  s.inference_p99_us = inference_.quantile(0.99);
  s.write_failed = write_failed_;
  return s;
}

}  // namespace sngnn2d::component
