#include "sngnn2d/component/component.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fastdds/dds/core/status/IncompatibleQosStatus.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <thread>
#include <unordered_map>

#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/latest_queue.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::component {
namespace {

using SteadyClock = std::chrono::steady_clock;

double microsecondsSince(SteadyClock::time_point t) {
  return std::chrono::duration<double, std::micro>(SteadyClock::now() - t).count();
}

struct Job {
  SceneInput input;
  SteadyClock::time_point received;
};

}  // namespace

struct Component::Impl {
  // What a ROS 2 namespace has: its keyless topics, reader and writers.
  struct Ros2Robot {
    std::string ns;
    TopicPtr scene_topic;
    TopicPtr grid_topic;
    TopicPtr raw_topic;
    ReaderPtr reader;
    WriterPtr grid_writer;
    WriterPtr raw_writer;
  };

  // Listener of a scene reader: takes every sample, converts, validates and queues it. Never
  // runs the engine, never lets an exception out.
  template <typename SceneMsg>
  class SceneListener : public dds::DataReaderListener {
   public:
    SceneListener(Impl& impl, std::string ns) : impl_(impl), ns_(std::move(ns)) {}

    void on_data_available(dds::DataReader* reader) override {
      try {
        SceneMsg sample;
        dds::SampleInfo info;
        while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
          if (info.valid_data) impl_.onScene(sample, ns_);
        }
      } catch (const std::exception& e) {
        impl_.logger_->error("scene listener: " + std::string(e.what()) + " (sample dropped)");
      } catch (...) {
        impl_.logger_->error("scene listener: unknown exception (sample dropped)");
      }
    }

    void on_subscription_matched(dds::DataReader* reader,
                                 const dds::SubscriptionMatchedStatus& status) override {
      try {
        impl_.matched_scene_writers_ += status.current_count_change;
        impl_.logger_->info("scene reader on '" + reader->get_topicdescription()->get_name() +
                            "': " + std::to_string(status.current_count) + " writer(s) matched");
      } catch (...) {
      }
    }

    void on_requested_incompatible_qos(dds::DataReader* reader,
                                       const dds::RequestedIncompatibleQosStatus& s) override {
      try {
        impl_.onIncompatible("scene reader", reader->get_topicdescription()->get_name(),
                             s.last_policy_id);
      } catch (...) {
      }
    }

   private:
    Impl& impl_;
    std::string ns_;
  };

  class WriterListener : public dds::DataWriterListener {
   public:
    WriterListener(Impl& impl, bool map_writer) : impl_(impl), map_writer_(map_writer) {}

    void on_publication_matched(dds::DataWriter* writer,
                                const dds::PublicationMatchedStatus& status) override {
      try {
        if (map_writer_) impl_.matched_map_readers_ += status.current_count_change;
        impl_.logger_->info("writer on '" + writer->get_topic()->get_name() +
                            "': " + std::to_string(status.current_count) + " reader(s) matched");
      } catch (...) {
      }
    }

    void on_offered_incompatible_qos(dds::DataWriter* writer,
                                     const dds::OfferedIncompatibleQosStatus& s) override {
      try {
        impl_.onIncompatible("writer", writer->get_topic()->get_name(), s.last_policy_id);
      } catch (...) {
      }
    }

   private:
    Impl& impl_;
    bool map_writer_;
  };

  Impl(dds::DomainParticipant& participant, ComponentConfig config,
       std::shared_ptr<const Engine> engine, std::shared_ptr<Logger> logger)
      : participant_(participant),
        config_(std::move(config)),
        engine_(std::move(engine)),
        logger_(logger ? std::move(logger) : std::make_shared<Logger>()),
        native_listener_(*this, ""),
        map_writer_listener_(*this, true),
        status_writer_listener_(*this, false) {
    if (!engine_) throw ConfigError("Component: engine is null");
    validate(config_);
    requireProfiles(usedProfiles(config_), false);
    for (auto& ns : config_.ros2_namespaces) ns = normaliseNamespace(ns);
    createEntities();
    for (int i = 0; i < config_.threads; ++i) workers_.emplace_back([this] { workerLoop(); });
    status_thread_ = std::thread([this] { statusLoop(); });
    logger_->info("component '" + config_.node_name + "' started: model '" +
                  engine_->header().name + "' version " + engine_->header().version +
                  (engine_->header().trained ? "" : " (UNTRAINED)") + ", " +
                  std::to_string(config_.threads) + " worker(s)");
  }

  ~Impl() { stop(); }

  // The profile names of the roles this configuration uses (the others are not checked).
  static QosProfileNames usedProfiles(const ComponentConfig& c) {
    QosProfileNames q = c.qos;
    const bool ros2 = !c.ros2_namespaces.empty();
    if (!c.native_input) q.scene_reader.clear();
    if (!c.outputs.native_costmap) q.costmap_writer.clear();
    if (!c.outputs.status) q.status_writer.clear();
    if (!ros2) q.ros2_scene_reader.clear();
    if (!ros2 || !(c.outputs.ros2_occupancy_grid || c.outputs.ros2_costmap_raw)) {
      q.ros2_costmap_writer.clear();
    }
    return q;
  }

  template <typename T>
  dds::TypeSupport typeSupport() {
    return dds::TypeSupport(new T());
  }

  // Keyed entities hold one instance per robot id: sized for max_robot_ids (Fast DDS's default is
  // 10). Fast DDS 2.9 never frees a writer's instance, not even on unregister_instance, so this is
  // the number of distinct robot ids the node can answer on the native topic in its life.
  // The scene reader gets twice as many (factor 2), so that a robot id beyond the writer's limit
  // still reaches the component and is counted (write_failed) rather than vanishing in Fast DDS.
  template <typename Qos>
  Qos sizedForRobotIds(Qos qos, int factor = 1) const {
    auto& limits = qos.resource_limits();
    const int ids = factor * config_.max_robot_ids;
    limits.max_instances = ids;
    if (qos.history().kind == dds::KEEP_LAST_HISTORY_QOS) {
      limits.max_samples_per_instance = std::max(1, qos.history().depth);
    }
    if (limits.max_samples_per_instance > 0) {
      limits.max_samples = ids * limits.max_samples_per_instance;
    }
    limits.allocated_samples = std::min(limits.allocated_samples, limits.max_samples);
    return qos;
  }

  dds::DataWriterQos writerQos(const std::string& profile) {
    dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
    if (!profile.empty() &&
        publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw ConfigError("Component: data_writer profile '" + profile + "' is not loaded");
    }
    return qos;
  }

  dds::DataReaderQos readerQos(const std::string& profile) {
    dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
    if (!profile.empty() &&
        subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw ConfigError("Component: data_reader profile '" + profile + "' is not loaded");
    }
    return qos;
  }

  void createEntities() {
    registerType(participant_, typeSupport<KeyedScenePubSubType>());
    registerType(participant_, typeSupport<KeyedCostMapPubSubType>());
    registerType(participant_, typeSupport<msg::Status_PubSubType>());
    if (!config_.ros2_namespaces.empty()) {
      registerType(participant_, typeSupport<ScenePubSubType>());
      registerType(participant_, typeSupport<msg::CostMap_PubSubType>());
      registerType(participant_, typeSupport<nav::OccupancyGrid_PubSubType>());
    }
    publisher_ = makePublisher(participant_);
    subscriber_ = makeSubscriber(participant_);

    const auto& t = config_.topics;
    const auto& q = config_.qos;
    const auto& o = config_.outputs;
    if (o.native_costmap) {
      costmap_topic_ = makeTopic(participant_, t.costmap, kKeyedCostMapTypeName);
      dds::DataWriterQos qos = sizedForRobotIds(writerQos(q.costmap_writer));
      if (config_.ownership_strength >= 0) {
        qos.ownership_strength().value = static_cast<std::uint32_t>(config_.ownership_strength);
      }
      costmap_writer_ = makeWriter(*publisher_, *costmap_topic_, qos, &map_writer_listener_);
    }
    if (o.status) {
      status_topic_ = makeTopic(participant_, t.status, kStatusTypeName);
      status_writer_ = makeWriter(*publisher_, *status_topic_, writerQos(q.status_writer),
                                  &status_writer_listener_);
    }
    for (const auto& ns : config_.ros2_namespaces) {
      auto robot = std::make_unique<Ros2Robot>();
      robot->ns = ns;
      if (o.ros2_occupancy_grid) {
        robot->grid_topic =
            makeTopic(participant_, ros2TopicName(ns, t.ros2_costmap), kOccupancyGridTypeName);
        robot->grid_writer = makeWriter(*publisher_, *robot->grid_topic,
                                        writerQos(q.ros2_costmap_writer), &map_writer_listener_);
      }
      if (o.ros2_costmap_raw) {
        robot->raw_topic =
            makeTopic(participant_, ros2TopicName(ns, t.ros2_costmap_raw), kCostMapTypeName);
        robot->raw_writer = makeWriter(*publisher_, *robot->raw_topic,
                                       writerQos(q.ros2_costmap_writer), &map_writer_listener_);
      }
      if (ns.size() > kMaxRobotIdLength && o.native_costmap) {
        logger_->warning("ROS 2 namespace '" + ns + "' is longer than " +
                         std::to_string(kMaxRobotIdLength) +
                         " characters: its maps are not published on the native topic");
      }
      ros2_by_id_[ns] = robot.get();
      ros2_.push_back(std::move(robot));
    }
    // Readers last: nothing arrives before every writer exists.
    for (auto& robot : ros2_) {
      auto listener = std::make_unique<SceneListener<msg::Scene_>>(*this, robot->ns);
      robot->scene_topic =
          makeTopic(participant_, ros2TopicName(robot->ns, t.ros2_scene), kSceneTypeName);
      robot->reader = makeReader(*subscriber_, *robot->scene_topic, readerQos(q.ros2_scene_reader),
                                 listener.get());
      ros2_listeners_.push_back(std::move(listener));
    }
    if (config_.native_input) {
      scene_topic_ = makeTopic(participant_, t.scene, kKeyedSceneTypeName);
      scene_reader_ = makeReader(*subscriber_, *scene_topic_,
                                 sizedForRobotIds(readerQos(q.scene_reader), 2), &native_listener_);
    }
  }

  void stop() {
    std::call_once(stopped_, [this] {
      // No more callbacks into us, then no more work, then the entities.
      if (scene_reader_) scene_reader_->set_listener(nullptr);
      for (auto& r : ros2_) {
        if (r->reader) r->reader->set_listener(nullptr);
      }
      queue_.close();
      {
        std::lock_guard lock(status_mutex_);
        stopping_ = true;
      }
      status_cv_.notify_all();
      for (auto& w : workers_) {
        if (w.joinable()) w.join();
      }
      if (status_thread_.joinable()) status_thread_.join();
      scene_reader_.reset();
      for (auto& r : ros2_) {
        r->reader.reset();
        r->grid_writer.reset();
        r->raw_writer.reset();
        r->scene_topic.reset();
        r->grid_topic.reset();
        r->raw_topic.reset();
      }
      ros2_by_id_.clear();
      ros2_.clear();
      costmap_writer_.reset();
      status_writer_.reset();
      scene_topic_.reset();
      costmap_topic_.reset();
      status_topic_.reset();
      subscriber_.reset();
      publisher_.reset();
      logger_->info("component '" + config_.node_name + "' stopped");
    });
  }

  // --- listener side --------------------------------------------------------------------------

  template <typename SceneMsg>
  void onScene(const SceneMsg& sample, const std::string& ns) {
    const auto received = SteadyClock::now();
    ++received_;
    std::string robot = ns.empty() ? sample.robot_id().to_string() : ns;
    try {
      if (robot.empty()) throw InvalidSceneError("onScene: robot_id is empty");
      Job job{sceneFromMsg(sample, config_.limits), received};
      job.input.robot_id = robot;
      if (auto error = checkScene(job.input.scene, config_.limits)) {
        throw InvalidSceneError(*error);
      }
      switch (queue_.push(robot, std::move(job))) {
        case PushResult::kReplaced:
          ++dropped_stale_;
          break;
        case PushResult::kFull:
          throw InvalidSceneError("onScene: robot_id '" + robot + "' is a new robot and all " +
                                  "max_robots = " + std::to_string(config_.max_robots) +
                                  " robot slots have scenes waiting or in work");
        case PushResult::kQueued:
        case PushResult::kClosed:
          break;
      }
    } catch (const std::invalid_argument& e) {
      reject(robot, e.what());
    }
  }

  void reject(const std::string& robot, const std::string& error) {
    ++rejected_invalid_;
    {
      std::lock_guard lock(error_mutex_);
      last_error_ = error;
      last_error_robot_ = robot;
    }
    logger_->warning("scene of robot '" + robot + "' rejected: " + error);
    requestStatus();
  }

  void onIncompatible(const std::string& who, const std::string& topic, dds::QosPolicyId_t id) {
    ++incompatible_qos_;
    logger_->error(who + " on '" + topic + "': a remote endpoint has an incompatible " +
                   qosPolicyName(id) + " QoS and is not matched (docs/qos.md)");
    requestStatus();
  }

  // --- worker side ----------------------------------------------------------------------------

  void workerLoop() {
    MapF acceptability;
    MapF cost;
    msg::KeyedCostMap_ keyed;
    msg::CostMap_ raw;
    nav::OccupancyGrid_ grid;
    while (auto item = queue_.pop()) {
      auto& [robot, job] = *item;
      try {
        process(job, acceptability, cost, keyed, raw, grid);
      } catch (const std::invalid_argument& e) {
        reject(robot, e.what());
      } catch (const std::exception& e) {
        logger_->error("robot '" + robot + "': " + e.what() + " (scene dropped)");
        reject(robot, e.what());
      }
      queue_.done(robot);
    }
  }

  void process(Job& job, MapF& acceptability, MapF& cost, msg::KeyedCostMap_& keyed,
               msg::CostMap_& raw, nav::OccupancyGrid_& grid) {
    const SceneInput& in = job.input;
    if (config_.scene_expiry_s > 0) {
      const double age_us = stampAgeUs(in.stamp).value_or(microsecondsSince(job.received));
      if (age_us > config_.scene_expiry_s * 1e6) {
        ++dropped_expired_;
        logger_->debug("scene of robot '" + in.robot_id + "' expired (" +
                       std::to_string(age_us / 1e3) + " ms old)");
        return;
      }
    }
    InferTiming timing;
    engine_->infer(in.scene, acceptability, &timing);
    cost = (1.0f - acceptability.array()).matrix();  // cost = 1 - acceptability

    MapMeta meta;
    meta.graph_us = timing.validate_us + timing.graph_us;
    meta.inference_us = timing.forward_us;
    meta.scene_age_us = stampAgeUs(in.stamp).value_or(microsecondsSince(job.received));

    const ModelHeader& model = engine_->header();
    const char* refused = nullptr;  // the first writer that refused the map
    if (costmap_writer_ && in.robot_id.size() <= kMaxRobotIdLength) {
      fillCostMap(in, cost, model, meta, config_.robot_frame, keyed);
      if (!costmap_writer_->write(&keyed)) refused = "native costmap";
    }
    if (auto it = ros2_by_id_.find(in.robot_id); it != ros2_by_id_.end()) {
      Ros2Robot& r = *it->second;
      if (r.grid_writer) {
        fillOccupancyGrid(cost, in.stamp, config_.robot_frame, grid);
        if (!r.grid_writer->write(&grid) && refused == nullptr) refused = "ROS 2 costmap";
      }
      if (r.raw_writer) {
        fillCostMap(in, cost, model, meta, config_.robot_frame, raw);
        if (!r.raw_writer->write(&raw) && refused == nullptr) refused = "ROS 2 costmap_raw";
      }
    }
    if (refused != nullptr) {
      // A full writer history (resource limits) refuses at scene rate: say it once per 100.
      if (write_failed_++ % 100 == 0) {
        logger_->error("robot '" + in.robot_id + "': the " + refused + " writer refused a map (" +
                       std::to_string(write_failed_.load()) +
                       " so far; resource limits, docs/robustness.md)");
      }
      return;
    }
    ++published_;
    latency_.add(microsecondsSince(job.received));
    inference_.add(meta.graph_us + meta.inference_us);
  }

  // --- status ---------------------------------------------------------------------------------

  void requestStatus() {
    {
      std::lock_guard lock(status_mutex_);
      status_requested_ = true;
    }
    status_cv_.notify_all();
  }

  void statusLoop() {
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

  void publishStatus() {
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

  StatusSnapshot snapshot() const {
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
    s.matched_scene_writers =
        static_cast<std::uint32_t>(std::max(0, matched_scene_writers_.load()));
    s.matched_map_readers = static_cast<std::uint32_t>(std::max(0, matched_map_readers_.load()));
    s.latency_p50_us = latency_.quantile(0.5);
    s.latency_p90_us = latency_.quantile(0.9);
    s.latency_p99_us = latency_.quantile(0.99);
    s.latency_max_us = latency_.max();
    s.inference_p50_us = inference_.quantile(0.5);
    s.inference_p99_us = inference_.quantile(0.99);
    s.write_failed = write_failed_;
    return s;
  }

  dds::DomainParticipant& participant_;
  ComponentConfig config_;
  std::shared_ptr<const Engine> engine_;
  std::shared_ptr<Logger> logger_;

  // Listeners are declared before the entities that call them, so they are destroyed after.
  SceneListener<msg::KeyedScene_> native_listener_;
  WriterListener map_writer_listener_;
  WriterListener status_writer_listener_;
  std::vector<std::unique_ptr<SceneListener<msg::Scene_>>> ros2_listeners_;

  PublisherPtr publisher_;
  SubscriberPtr subscriber_;
  TopicPtr scene_topic_;
  TopicPtr costmap_topic_;
  TopicPtr status_topic_;
  WriterPtr costmap_writer_;
  WriterPtr status_writer_;
  ReaderPtr scene_reader_;
  std::vector<std::unique_ptr<Ros2Robot>> ros2_;
  std::unordered_map<std::string, Ros2Robot*> ros2_by_id_;

  LatestQueue<Job> queue_{static_cast<std::size_t>(config_.max_robots)};
  std::vector<std::thread> workers_;
  std::thread status_thread_;
  std::once_flag stopped_;

  std::mutex status_mutex_;
  std::condition_variable status_cv_;
  bool status_requested_ = false;
  bool stopping_ = false;

  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> dropped_stale_{0};
  std::atomic<std::uint64_t> dropped_expired_{0};
  std::atomic<std::uint64_t> rejected_invalid_{0};
  std::atomic<std::uint64_t> write_failed_{0};
  std::atomic<std::uint32_t> incompatible_qos_{0};
  std::atomic<int> matched_scene_writers_{0};
  std::atomic<int> matched_map_readers_{0};
  mutable std::mutex error_mutex_;
  std::string last_error_;
  std::string last_error_robot_;
  LatencyWindow latency_;
  LatencyWindow inference_;
};

Component::Component(dds::DomainParticipant& participant, ComponentConfig config,
                     std::shared_ptr<const Engine> engine, std::shared_ptr<Logger> logger)
    : impl_(std::make_unique<Impl>(participant, std::move(config), std::move(engine),
                                   std::move(logger))) {}

Component::~Component() = default;

void Component::stop() {
  impl_->stop();
}

StatusSnapshot Component::status() const {
  return impl_->snapshot();
}

const ComponentConfig& Component::config() const {
  return impl_->config_;
}

}  // namespace sngnn2d::component
