// Private to the component library: scenes assembled from what a ROS 2 robot publishes
// (docs/ros2.md). Per robot namespace, a best-effort reader of people_msgs/People; per resolved
// TF topic pair, the readers of /tf (reliable, volatile, keep last 100) and /tf_static (reliable,
// transient local, keep last 100) feeding one adapters::TfBuffer; per resolved map topic, a reader
// of nav_msgs/OccupancyGrid (reliable, transient local, keep last 1) feeding one
// adapters::MapWalls. Each people message (or each tick of assemble_rate_hz) becomes one
// robot-frame Scene: people and their velocities through TF at the message's stamp, headings
// guessed (adapters::HeadingTracker), walls from the map around the robot's pose in the map frame,
// objects from the YAML file, interactions detected (engine interactions.hpp); the scene then takes
// the path of any incoming Scene_ (validation, newest-per-robot queue, inference, outputs).
//
// Nothing here runs the engine; every listener catches everything.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/logger.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/stats.hpp"

namespace sngnn2d::component {

/// The counters of the ROS 2 input assembly (fields of Status_).
struct Ros2InputCounters {
  std::atomic<std::uint64_t> assembled{0};
  std::atomic<std::uint64_t> stale{0};
  std::atomic<std::uint64_t> tf_failures{0};
  std::atomic<std::uint64_t> input_errors{0};
  std::atomic<std::uint64_t> heading_velocity{0};
  std::atomic<std::uint64_t> heading_memory{0};
  std::atomic<std::uint64_t> heading_group{0};
  std::atomic<std::uint64_t> heading_robot{0};

  void addTo(StatusSnapshot& s) const;
};

class Ros2Inputs {
 public:
  /// An assembled scene, for the component's queue (the path of an incoming Scene_).
  using Enqueue = std::function<void(SceneInput&&)>;

  /// Creates the readers of every namespace whose ros2InputsFor(ns).enabled.
  /// @throws ConfigError for an unreadable objects file; DdsError when Fast DDS refuses an entity.
  Ros2Inputs(dds::DomainParticipant& participant, dds::Subscriber& subscriber,
             const ComponentConfig& config, std::shared_ptr<Logger> logger, Enqueue enqueue,
             std::function<void()> request_status);
  ~Ros2Inputs();
  Ros2Inputs(const Ros2Inputs&) = delete;
  Ros2Inputs& operator=(const Ros2Inputs&) = delete;

  /// Detaches the listeners, stops the assembly timer, deletes the readers. Idempotent.
  void stop();

  const Ros2InputCounters& counters() const;

  /// Namespaces served from ROS 2 inputs.
  std::vector<std::string> namespaces() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sngnn2d::component
