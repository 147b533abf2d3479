#include "sngnn2d/component/costmap_client.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "keyed_qos.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/dds_ptr.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::component {
namespace {

using SteadyClock = std::chrono::steady_clock;
constexpr const char* kWhere = "CostMapClient";

// Maps kept per robot for waitFor(): enough for a few answers arriving out of order.
constexpr std::size_t kRecentMaps = 8;
/// DDS samples remembered per robot to drop a second delivery of the same sample.
constexpr std::size_t kRecentSamples = 64;

// RTPS serial number order (RFC 1982 style, 32 bits): a is b or within 2^31 after it.
bool atOrAfter(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::int32_t>(a - b) >= 0;
}

void validateOptions(const CostMapClientOptions& o) {
  if (o.robot_id.empty() || o.robot_id.size() > kMaxRobotIdLength) {
    throw ConfigError(std::string(kWhere) + ": robot_id '" + o.robot_id + "' must have 1.." +
                      std::to_string(kMaxRobotIdLength) + " characters (a string<" +
                      std::to_string(kMaxRobotIdLength) + "> key on the native topics)");
  }
  if (o.frame_id.size() > kMaxFrameIdLength) {
    throw ConfigError(std::string(kWhere) + ": frame_id has " + std::to_string(o.frame_id.size()) +
                      " bytes, more than kMaxFrameIdLength = " + std::to_string(kMaxFrameIdLength));
  }
  if (o.costmap_topic.empty()) throw ConfigError(std::string(kWhere) + ": costmap_topic is empty");
  check::positive(o.reply_timeout_s, kWhere, "reply_timeout_s");
  check::that(o.attempts >= 1, kWhere, "attempts", o.attempts, "must be >= 1");
  check::inRange(o.max_robot_ids, 1, 65536, kWhere, "max_robot_ids");
  if (!o.scene_topic.empty() && !o.scene_writer_profile.empty() &&
      !profileExists(ProfileKind::DataWriter, o.scene_writer_profile)) {
    throw ConfigError(std::string(kWhere) + ": data_writer profile '" + o.scene_writer_profile +
                      "' (scene_writer_profile) is not loaded (loadQosFile, qos.hpp)");
  }
  if (!o.costmap_reader_profile.empty() &&
      !profileExists(ProfileKind::DataReader, o.costmap_reader_profile)) {
    throw ConfigError(std::string(kWhere) + ": data_reader profile '" + o.costmap_reader_profile +
                      "' (costmap_reader_profile) is not loaded (loadQosFile, qos.hpp)");
  }
}

}  // namespace

struct CostMapClient::Impl : public dds::DataWriterListener, public dds::DataReaderListener {
  // A received map with its arrival ordinal (1, 2, ... over the client's life).
  struct Entry {
    std::uint64_t arrival = 0;
    CostMapReply reply;
  };

  Impl(dds::DomainParticipant& participant, CostMapClientOptions o, Callback cb)
      : options(std::move(o)), callback(std::move(cb)) {
    validateOptions(options);
    registerType(participant, dds::TypeSupport(new KeyedScenePubSubType()));
    registerType(participant, dds::TypeSupport(new KeyedCostMapPubSubType()));
    if (!options.scene_topic.empty()) {
      publisher = makePublisher(participant);
      scene_topic = makeTopic(participant, options.scene_topic, kKeyedSceneTypeName);
      dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
      if (!options.scene_writer_profile.empty()) {
        publisher->get_datawriter_qos_from_profile(options.scene_writer_profile, wq);
      }
      wq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      writer = makeWriter(*publisher, *scene_topic,
                          detail::sizedForInstances(wq, options.max_robot_ids), this);
    }
    subscriber = makeSubscriber(participant);
    map_topic = makeTopic(participant, options.costmap_topic, kKeyedCostMapTypeName);
    dds::DataReaderQos rq = dds::DATAREADER_QOS_DEFAULT;
    if (!options.costmap_reader_profile.empty()) {
      subscriber->get_datareader_qos_from_profile(options.costmap_reader_profile, rq);
    }
    reader = makeReader(*subscriber, *map_topic,
                        detail::sizedForInstances(rq, options.max_robot_ids), this);
  }

  ~Impl() override {
    // Listeners off (the deleters do it) before anything they use goes.
    reader.reset();
    writer.reset();
  }

  // --- DDS listeners (Fast DDS's threads) -----------------------------------------------------

  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched_readers = s.current_count;
  }

  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matched_writers = s.current_count;
  }

  void on_data_available(dds::DataReader* r) override {
    try {
      msg::KeyedCostMap_ m;
      dds::SampleInfo info;
      while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) onMap(std::move(m), info.publication_handle, info.sample_identity);
        m = msg::KeyedCostMap_();
      }
    } catch (...) {
      // Nothing may leave a listener (std::bad_alloc, a throwing callback): the map is dropped.
    }
  }

  void onMap(msg::KeyedCostMap_&& m, const dds::InstanceHandle_t& writer_handle,
             const eprosima::fastrtps::rtps::SampleIdentity& sample) {
    std::string robot = m.robot_id().to_string();
    if (!options.all_robots && robot != options.robot_id) return;
    // Exactly once: a DDS sample (writer GUID and its sequence number) handed out a second time
    // is dropped and counted. Fast DDS 2.9 was seen delivering a window of best-effort samples
    // twice on a heavily loaded host (shared memory and UDP both enabled); a node that publishes
    // two maps for one scene makes two samples, so that is never hidden here.
    {
      std::lock_guard lock(mutex);
      auto& seen = samples[robot];
      for (const auto& id : seen) {
        if (id == sample) {
          ++duplicates;
          return;
        }
      }
      if (seen.size() == kRecentSamples) seen.pop_front();
      seen.push_back(sample);
    }
    CostMapReply reply;
    try {
      reply.cost = costFromMsg(m);
    } catch (const std::invalid_argument&) {
      ++malformed;
      return;
    }
    reply.latency_us = stampAgeUs(m.header().stamp()).value_or(-1.0);
    reply.robot_id = std::move(robot);
    std::ostringstream handle;
    handle << writer_handle;
    reply.writer = handle.str();
    reply.sequence_number = m.sequence_number();
    reply.message = std::make_shared<const msg::KeyedCostMap_>(std::move(m));
    // The callback first: whoever request() or waitFor() wakes knows it has seen the map too.
    if (callback) {
      try {
        callback(reply);
      } catch (...) {
        // A throwing callback must not end the listener; the map is still kept.
      }
    }
    {
      std::lock_guard lock(mutex);
      auto& recent = maps[reply.robot_id];
      if (recent.size() == kRecentMaps) recent.pop_front();
      recent.push_back({++arrivals, std::move(reply)});
    }
    arrived.notify_all();
  }

  // --- sending --------------------------------------------------------------------------------

  void write(const msg::KeyedScene_& m) {
    if (!writer) {
      throw std::logic_error(std::string(kWhere) +
                             ": a listener only (scene_topic is empty) cannot send scenes");
    }
    if (!writer->write(const_cast<msg::KeyedScene_*>(&m))) {
      throw DdsError(std::string(kWhere) + ": the scene writer refused scene " +
                     std::to_string(m.sequence_number()) + " of robot '" +
                     m.robot_id().to_string() + "'");
    }
  }

  // Sets the client's fields in `m` and sends it; returns its sequence number.
  std::uint32_t sendOwn(msg::KeyedScene_& m) {
    const auto& stamp = m.header().stamp();
    if (stamp.sec() == 0 && stamp.nanosec() == 0) m.header().stamp(stampNow());
    m.robot_id(options.robot_id);
    const std::uint32_t seq = ++sequence;
    m.sequence_number(seq);
    write(m);
    return seq;
  }

  msg::KeyedScene_ messageOf(const Scene& scene) const {
    msg::KeyedScene_ m;
    sceneToMsg(scene, m);
    m.header().frame_id(options.frame_id);
    return m;
  }

  // The first recent map of `robot` accepted by `ok`, waiting until `deadline`.
  template <typename Accept>
  std::optional<CostMapReply> waitUntil(const std::string& robot, SteadyClock::time_point deadline,
                                        Accept ok) const {
    std::unique_lock lock(mutex);
    std::optional<CostMapReply> found;
    arrived.wait_until(lock, deadline, [&] {
      const auto it = maps.find(robot);
      if (it == maps.end()) return false;
      for (const Entry& e : it->second) {
        if (ok(e)) {
          found = e.reply;
          return true;
        }
      }
      return false;
    });
    return found;
  }

  std::optional<CostMapReply> request(msg::KeyedScene_ m) {
    std::lock_guard serial(request_mutex);
    std::uint64_t before = 0;
    {
      std::lock_guard lock(mutex);
      before = arrivals;
    }
    const auto timeout = std::chrono::duration_cast<SteadyClock::duration>(
        std::chrono::duration<double>(options.reply_timeout_s));
    // A scene the client stamps is stamped again on every attempt: the node's expiry measures
    // from the stamp, and a resent scene is a new one to it.
    const bool restamp = m.header().stamp().sec() == 0 && m.header().stamp().nanosec() == 0;
    std::uint32_t first = 0;
    for (int attempt = 0; attempt < options.attempts; ++attempt) {
      if (restamp) m.header().stamp(stampNow());
      const std::uint32_t seq = sendOwn(m);
      if (attempt == 0) first = seq;
      // An answer to this attempt or to an earlier one of this call (the same scene), arrived
      // after the first was sent: never a map left from an earlier call or an earlier client.
      auto reply = waitUntil(options.robot_id, SteadyClock::now() + timeout, [&](const Entry& e) {
        const std::uint32_t s = e.reply.sequence_number;
        return e.arrival > before && atOrAfter(s, first) && atOrAfter(seq, s);
      });
      if (reply) return reply;
    }
    return std::nullopt;
  }

  const std::string& robotOrOwn(const std::string& robot) const {
    return robot.empty() ? options.robot_id : robot;
  }

  CostMapClientOptions options;
  Callback callback;

  PublisherPtr publisher;
  SubscriberPtr subscriber;
  TopicPtr scene_topic;
  TopicPtr map_topic;
  WriterPtr writer;
  ReaderPtr reader;

  std::atomic<int> matched_readers{0};
  std::atomic<int> matched_writers{0};
  std::atomic<std::uint32_t> sequence{0};
  std::atomic<std::uint64_t> malformed{0};
  std::atomic<std::uint64_t> duplicates{0};
  std::mutex request_mutex;

  mutable std::mutex mutex;
  mutable std::condition_variable arrived;
  std::unordered_map<std::string, std::deque<Entry>> maps;  // the last kRecentMaps per robot
  std::uint64_t arrivals = 0;                               // maps taken (received())
  // The last kRecentSamples DDS samples per robot (duplicate deliveries are dropped).
  std::unordered_map<std::string, std::deque<eprosima::fastrtps::rtps::SampleIdentity>> samples;
};

CostMapClient::CostMapClient(dds::DomainParticipant& participant, CostMapClientOptions options,
                             Callback on_map)
    : impl_(std::make_unique<Impl>(participant, std::move(options), std::move(on_map))) {}

CostMapClient::~CostMapClient() = default;

bool CostMapClient::waitForNode(std::chrono::milliseconds timeout) const {
  const auto end = SteadyClock::now() + timeout;
  const bool sends = impl_->writer != nullptr;
  while ((sends && impl_->matched_readers <= 0) || impl_->matched_writers <= 0) {
    if (SteadyClock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

int CostMapClient::matchedSceneReaders() const {
  return impl_->matched_readers;
}

int CostMapClient::matchedMapWriters() const {
  return impl_->matched_writers;
}

std::optional<CostMapReply> CostMapClient::request(const Scene& scene) {
  return impl_->request(impl_->messageOf(scene));  // zero stamp: stamped at every attempt
}

std::optional<CostMapReply> CostMapClient::request(const msg::KeyedScene_& message) {
  return impl_->request(message);
}

std::uint32_t CostMapClient::send(const Scene& scene) {
  msg::KeyedScene_ m = impl_->messageOf(scene);
  m.header().stamp(stampNow());
  return impl_->sendOwn(m);
}

std::uint32_t CostMapClient::send(const msg::KeyedScene_& message) {
  msg::KeyedScene_ m = message;
  return impl_->sendOwn(m);
}

void CostMapClient::publish(const msg::KeyedScene_& message) {
  impl_->write(message);
}

std::optional<CostMapReply> CostMapClient::waitFor(std::uint32_t sequence_number,
                                                   std::chrono::milliseconds timeout,
                                                   const std::string& robot_id) const {
  return impl_->waitUntil(
      impl_->robotOrOwn(robot_id), SteadyClock::now() + timeout,
      [&](const Impl::Entry& e) { return atOrAfter(e.reply.sequence_number, sequence_number); });
}

std::optional<CostMapReply> CostMapClient::latest(const std::string& robot_id) const {
  std::lock_guard lock(impl_->mutex);
  const auto it = impl_->maps.find(impl_->robotOrOwn(robot_id));
  if (it == impl_->maps.end() || it->second.empty()) return std::nullopt;
  return it->second.back().reply;
}

std::uint64_t CostMapClient::received() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->arrivals;
}

std::uint64_t CostMapClient::malformed() const {
  return impl_->malformed;
}

std::uint64_t CostMapClient::duplicates() const {
  return impl_->duplicates;
}

const CostMapClientOptions& CostMapClient::options() const {
  return impl_->options;
}

}  // namespace sngnn2d::component
