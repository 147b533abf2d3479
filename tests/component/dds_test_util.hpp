// Helpers of the component's loopback tests: participants on 127.0.0.1 only, the options of the
// library's CostMapClient (scenes out, maps in: every test talks to the node's native topics
// through it), typed readers and writers for the other topics (Status, ROS 2, foreign writers)
// that record what they see, waiting for match events (never a fixed sleep), a model made at test
// time and scenes whose answer the test computes with the engine directly.
//
// Every participant uses sngnn2d_participant_localhost (qos/sngnn2d_qos.xml): UDP restricted to
// 127.0.0.1 plus shared memory, unicast discovery to 127.0.0.1, no multicast, short initial
// announcements. Each test uses its own domain id (1..101) so that tests never see each other.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sngnn2d/component/component.hpp"
#include "sngnn2d/component/costmap_client.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d::test {

namespace comp = sngnn2d::component;
namespace dds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

inline const std::filesystem::path kQosFile =
    std::filesystem::path(SNGNN2D_SOURCE_DIR) / "qos" / "sngnn2d_qos.xml";
inline constexpr const char* kTestParticipantProfile = "sngnn2d_participant_localhost";

/// Loads the shipped profiles once per process.
inline void loadTestQos() {
  static const bool loaded = [] {
    comp::loadQosFile(kQosFile);
    return true;
  }();
  (void)loaded;
}

inline comp::ParticipantPtr testParticipant(int domain,
                                            const std::string& profile = kTestParticipantProfile) {
  loadTestQos();
  return comp::makeParticipant(domain, profile);
}

/// Polls `done` until it holds or `timeout` passes. @return whether it held.
inline bool waitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout = 10s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

/// A file removed when the process ends (static destruction).
struct TemporaryFile {
  std::filesystem::path path;
  ~TemporaryFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

/// A random model written to a temporary file, and an engine on it (one per test process).
inline const std::filesystem::path& testModelPath() {
  static const TemporaryFile file{
      std::filesystem::temp_directory_path() /
      ("sngnn2d_component_test_" + std::to_string(::getpid()) + ".model")};
  static const bool saved =
      (saveModel(initRandomModel(ArchitectureOptions{}, 1234), file.path), true);
  (void)saved;
  return file.path;
}

inline std::shared_ptr<const Engine> testEngine() {
  static const std::shared_ptr<const Engine> engine =
      std::make_shared<const Engine>(loadModel(testModelPath()));
  return engine;
}

/// A small valid robot-frame scene; `variant` moves the people so that scenes differ.
inline Scene makeScene(int variant = 0) {
  Scene s;
  const double d = 0.3 * variant;
  s.humans = {{1, 1.5 + d, 0.5, M_PI, 0.0, 0.0},
              {2, 1.5 + d, -0.5, 0.0, 0.1, 0.0},
              {3, -2.0, 1.0 - d, M_PI / 2, 0.0, 0.0}};
  s.objects = {{10, -1.0, -2.0 + d, 0.0}};
  s.room = {{-3.5, -3.5}, {3.5, -3.5}, {3.5, 3.5}, {-3.5, 3.5}};
  s.interactions = {{1, 2}, {2, 1}, {3, 10}};
  return s;
}

/// A scene message as a writer sends it.
template <typename SceneMsg>
SceneMsg sceneMsg(const Scene& scene, const std::string& robot_id, std::uint32_t seq) {
  SceneMsg m;
  comp::sceneToMsg(scene, m);
  m.header().stamp(comp::stampNow());
  m.header().frame_id("base_link");
  m.robot_id(robot_id);
  m.sequence_number(seq);
  return m;
}

/// What the component must answer: 1 - engine(scene as it arrives), engine cell order.
template <typename SceneMsg>
MapF expectedCost(const SceneMsg& m) {
  const MapF acceptability = testEngine()->infer(comp::sceneFromMsg(m).scene);
  return (1.0f - acceptability.array()).matrix();
}

/// What the component must answer for a robot-frame scene sent by a CostMapClient (it travels as
/// a message: walls as float32).
inline MapF expectedCost(const Scene& scene) {
  comp::msg::KeyedScene_ m;
  comp::sceneToMsg(scene, m);
  return expectedCost(m);
}

/// Options of a test's CostMapClient: robot `robot_id`, maps read with `reader_profile` (the node's
/// costmap_writer profile or one compatible with it), answers awaited 2 s, 5 times.
inline comp::CostMapClientOptions clientOptions(
    const std::string& robot_id, const std::string& reader_profile = "sngnn2d_realtime",
    bool all_robots = false) {
  loadTestQos();
  comp::CostMapClientOptions o;
  o.robot_id = robot_id;
  o.costmap_reader_profile = reader_profile;
  o.all_robots = all_robots;
  o.reply_timeout_s = 2.0;
  return o;
}

/// Polls `client`'s newest map until `pred` holds for it (a condition that stays true for later
/// maps, such as "stamped after t"). @return that map, std::nullopt after `timeout`.
inline std::optional<comp::CostMapReply> waitForMap(
    const comp::CostMapClient& client, const std::function<bool(const comp::CostMapReply&)>& pred,
    std::chrono::milliseconds timeout = 10s) {
  std::optional<comp::CostMapReply> found;
  waitUntil(
      [&] {
        found = client.latest();
        return found && pred(*found);
      },
      timeout);
  if (found && !pred(*found)) found.reset();
  return found;
}

/// A writer of T with match counting.
template <typename PubSubType>
class TestWriter : public dds::DataWriterListener {
 public:
  using Msg = typename PubSubType::type;

  TestWriter(dds::DomainParticipant& p, const std::string& topic, const std::string& profile) {
    comp::registerType(p, dds::TypeSupport(new PubSubType()));
    publisher_ = comp::makePublisher(p);
    topic_ = comp::makeTopic(p, topic, PubSubType().getName());
    dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
    if (!profile.empty()) publisher_->get_datawriter_qos_from_profile(profile, qos);
    writer_ = comp::makeWriter(*publisher_, *topic_, qos, this);
  }
  ~TestWriter() override { writer_.reset(); }

  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched_ = s.current_count;
  }
  void on_offered_incompatible_qos(dds::DataWriter*,
                                   const dds::OfferedIncompatibleQosStatus&) override {
    ++incompatible_;
  }

  bool waitForMatch(std::chrono::milliseconds timeout = 10s) {
    return waitUntil([&] { return matched_ > 0; }, timeout);
  }
  bool write(Msg& m) { return writer_->write(&m); }
  int matched() const { return matched_; }
  int incompatible() const { return incompatible_; }
  dds::DataWriter& writer() { return *writer_; }

 private:
  comp::PublisherPtr publisher_;
  comp::TopicPtr topic_;
  comp::WriterPtr writer_;
  std::atomic<int> matched_{0};
  std::atomic<int> incompatible_{0};
};

/// A reader of T that keeps every sample it takes (Status, ROS 2 topics: the native maps are the
/// CostMapClient's).
template <typename PubSubType>
class TestReader : public dds::DataReaderListener {
 public:
  using Msg = typename PubSubType::type;

  TestReader(dds::DomainParticipant& p, const std::string& topic, const std::string& profile,
             std::function<void(dds::DataReaderQos&)> tweak = {}) {
    comp::registerType(p, dds::TypeSupport(new PubSubType()));
    subscriber_ = comp::makeSubscriber(p);
    topic_ = comp::makeTopic(p, topic, PubSubType().getName());
    dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
    if (!profile.empty()) subscriber_->get_datareader_qos_from_profile(profile, qos);
    if (tweak) tweak(qos);
    reader_ = comp::makeReader(*subscriber_, *topic_, qos, this);
  }
  ~TestReader() override { reader_.reset(); }

  void on_data_available(dds::DataReader* reader) override {
    Msg m;
    dds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex_);
      samples_.push_back(m);
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matched_ = s.current_count;
  }
  void on_requested_incompatible_qos(dds::DataReader*,
                                     const dds::RequestedIncompatibleQosStatus& s) override {
    last_policy_ = s.last_policy_id;
    ++incompatible_;
  }

  bool waitForMatch(std::chrono::milliseconds timeout = 10s) {
    return waitUntil([&] { return matched_ > 0; }, timeout);
  }
  /// Waits until a sample satisfies `pred`; returns a copy of the first one that does.
  std::optional<Msg> waitFor(const std::function<bool(const Msg&)>& pred,
                             std::chrono::milliseconds timeout = 10s) {
    std::optional<Msg> found;
    waitUntil(
        [&] {
          std::lock_guard lock(mutex_);
          for (const auto& m : samples_) {
            if (pred(m)) {
              found = m;
              return true;
            }
          }
          return false;
        },
        timeout);
    return found;
  }
  std::vector<Msg> samples() const {
    std::lock_guard lock(mutex_);
    return {samples_.begin(), samples_.end()};
  }
  int matched() const { return matched_; }
  int incompatible() const { return incompatible_; }
  dds::QosPolicyId_t lastPolicy() const { return last_policy_; }

 private:
  comp::SubscriberPtr subscriber_;
  comp::TopicPtr topic_;
  comp::ReaderPtr reader_;
  mutable std::mutex mutex_;
  std::deque<Msg> samples_;
  std::atomic<int> matched_{0};
  std::atomic<int> incompatible_{0};
  std::atomic<dds::QosPolicyId_t> last_policy_{dds::INVALID_QOS_POLICY_ID};
};

/// A configuration for tests: no expiry surprises on a loaded CI machine, fast status.
inline comp::ComponentConfig testConfig() {
  comp::ComponentConfig c;
  c.scene_expiry_s = 30.0;
  c.status_period_s = 0.2;
  return c;
}

/// A quiet logger for tests (warnings and errors still show).
inline std::shared_ptr<comp::Logger> testLogger() {
  return std::make_shared<comp::Logger>(comp::LogLevel::Warning);
}

/// A node (Component) in its own participant and a CostMapClient in another, on `domain`.
struct NodeClientRig {
  NodeClientRig(int domain, comp::ComponentConfig config, comp::CostMapClientOptions options,
                std::shared_ptr<const Engine> engine = testEngine(),
                comp::CostMapClient::Callback on_map = nullptr)
      : node_participant(testParticipant(domain)),
        node(*node_participant, std::move(config), std::move(engine), testLogger()),
        app_participant(testParticipant(domain)),
        client(*app_participant, std::move(options), std::move(on_map)) {}

  /// Both directions matched on both sides.
  bool matched() {
    return client.waitForNode(10s) && waitUntil([&] {
             const auto s = node.status();
             return s.matched_scene_writers > 0 && s.matched_map_readers > 0;
           });
  }

  comp::ParticipantPtr node_participant;
  comp::Component node;
  comp::ParticipantPtr app_participant;
  comp::CostMapClient client;
};

}  // namespace sngnn2d::test
