// sngnn2d::component::CostMapClient: the client side of the node's native topics, as nav2's
// CostmapSubscriber is for its costmap topic. It publishes KeyedScene_ for one robot id and
// receives that robot's KeyedCostMap_, so a program can ask "the map for this scene" and wait for
// the answer with that sequence number.
//
// clang-format off
//   auto participant = makeParticipant(domain, "sngnn2d_participant_localhost");
//   CostMapClient client(*participant, {.robot_id = "robot7"});
//   client.waitForNode(std::chrono::seconds(10));    // the node's reader and writer matched
//   std::optional<CostMapReply> reply = client.request(scene);   // send, wait, retry
//   if (reply) use(reply->cost);                     // robot frame, cost = 1 - acceptability
// clang-format on
//
// Every map the node publishes for this robot id is also kept (latest()) and handed to an
// optional callback (in the DDS listener thread: keep it short; it runs before request() or
// waitFor() return that map; an exception from it is dropped), so the client also serves
// programs that only listen (viewers, benchmarks, soak tests). With `all_robots` the client takes
// every robot's maps: one reader for a fleet driven from one process, where a client per robot
// would deserialise every map once per robot.
//
// Sequence numbers are compared as RTPS serial numbers (32-bit wrap-around): "a later one" is
// within 2^31 after.
//
// Thread safety: every method may be called from several threads; request() calls are serialised
// (one outstanding scene per client, as the node keeps only the newest scene per robot anyway).
#pragma once

#include <chrono>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "sngnn2d/scene.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d_msgs::msg::dds_ {
class KeyedScene_;
class KeyedCostMap_;
}  // namespace sngnn2d_msgs::msg::dds_

namespace sngnn2d::component {

/// A map received from the node.
struct CostMapReply {
  std::string robot_id;               ///< the client's, or any robot's with all_robots
  std::uint32_t sequence_number = 0;  ///< the scene's number, echoed by the node
  MapF cost;                          ///< kMapSize x kMapSize, robot frame, cost in [0, 1]
  double latency_us = -1.0;           ///< scene stamp to arrival (wall clock) [us]; -1: no stamp
  std::string writer;  ///< the node's map writer (its instance handle, hex): tells two nodes apart
  std::shared_ptr<const sngnn2d_msgs::msg::dds_::KeyedCostMap_> message;  ///< as received
};

struct CostMapClientOptions {
  std::string robot_id = "client";     ///< key of the scenes sent and the maps taken (1..11 chars)
  std::string frame_id = "base_link";  ///< header.frame_id of the scenes sent (robot frame)
  /// The node's native scene topic; empty: a listener only, with no scene writer (a viewer that
  /// must not count as a scene publisher in the node's Status): request(), send() and publish()
  /// then throw std::logic_error.
  std::string scene_topic = "sngnn2d/scene";
  std::string costmap_topic = "sngnn2d/costmap";  ///< the node's native map topic
  /// QoS profiles of qos/sngnn2d_qos.xml (must be loaded, qos.hpp) the writer and reader start
  /// from; empty: Fast DDS's defaults. The scene writer is made reliable whatever the profile
  /// says (a reliable writer matches a best-effort reader too); the reader must match the node's
  /// map writer (sngnn2d_realtime for the node's defaults).
  std::string scene_writer_profile = "sngnn2d_realtime";
  std::string costmap_reader_profile = "sngnn2d_realtime";
  /// How long request() waits for the answer to one scene before sending it again [s], and how
  /// many times it sends it. The node keeps only the newest scene per robot and may drop a scene
  /// that arrives while it is busy, so a lost answer is normal under load, not an error.
  double reply_timeout_s = 1.0;
  int attempts = 5;
  /// Take every robot's maps, not only robot_id's (see above). The callback and latest(id) /
  /// waitFor(..., id) then serve any robot id; received() counts them all.
  bool all_robots = false;
  /// Robot ids (keyed instances) the writer and reader hold (1..65536; the node's max_robot_ids).
  /// The reader sees every robot's maps on the topic even when it keeps one robot's: it must have
  /// room for all of them, or Fast DDS drops the maps of instances beyond its limit.
  int max_robot_ids = 1024;
};

class CostMapClient {
 public:
  using Callback = std::function<void(const CostMapReply&)>;

  /// Creates a publisher, a subscriber, the two topics (registering the keyed types if needed)
  /// and the writer and reader in `participant`, which must outlive the client.
  /// @throws ConfigError for unusable options (robot id empty or longer than kMaxRobotIdLength,
  ///         attempts < 1, timeout not positive and finite, max_robot_ids outside 1..65536, a
  ///         profile that is not loaded); DdsError when Fast DDS refuses an entity (everything
  ///         created is deleted).
  CostMapClient(eprosima::fastdds::dds::DomainParticipant& participant,
                CostMapClientOptions options = {}, Callback on_map = nullptr);
  /// Detaches the listeners first: no callback runs once the destructor has begun.
  ~CostMapClient();
  CostMapClient(const CostMapClient&) = delete;
  CostMapClient& operator=(const CostMapClient&) = delete;

  /// Waits until the scene writer (unless listening only) and the map reader have each matched at
  /// least one node.
  /// @return false when `timeout` passed first.
  bool waitForNode(std::chrono::milliseconds timeout) const;
  /// Remote readers of the scene topic and remote writers of the map topic matched now (two
  /// nodes on the same topics: 2 each).
  int matchedSceneReaders() const;
  int matchedMapWriters() const;

  /// Publishes `scene` (robot frame) with a new sequence number and waits for the map with that
  /// number; sends it again with a new number after reply_timeout_s, `attempts` times in all. A
  /// late answer to an earlier attempt of the same call is taken too (it answers the same scene).
  /// @return the map, or std::nullopt when no answer came after every attempt.
  /// @throws DdsError when the writer refuses the sample; std::logic_error for a listener only.
  std::optional<CostMapReply> request(const Scene& scene);
  /// As request(Scene) for a prepared message (a scene in another frame with its robot pose):
  /// robot_id and sequence number are set by the client, and header.stamp when it is zero (then
  /// at every attempt, as for request(Scene); a stamp of the caller's is kept for every attempt).
  std::optional<CostMapReply> request(const sngnn2d_msgs::msg::dds_::KeyedScene_& message);

  /// Publishes `scene` (stamped now, frame_id) with the next sequence number and returns that
  /// number, without waiting. @throws DdsError when the writer refuses the sample.
  std::uint32_t send(const Scene& scene);
  /// As send(Scene) for a prepared message (robot_id, sequence number, a zero stamp: the client's).
  std::uint32_t send(const sngnn2d_msgs::msg::dds_::KeyedScene_& message);
  /// Publishes `message` exactly as given: robot id, sequence number, stamp are the caller's (a
  /// deliberately invalid scene, another robot of a fleet driven from one process). The client's
  /// own sequence numbers are not touched. @throws DdsError when the writer refuses the sample.
  void publish(const sngnn2d_msgs::msg::dds_::KeyedScene_& message);

  /// Waits for a map of `robot_id` (empty: the client's) answering `sequence_number` or a later
  /// one, among the last maps received for it; std::nullopt on timeout.
  std::optional<CostMapReply> waitFor(std::uint32_t sequence_number,
                                      std::chrono::milliseconds timeout,
                                      const std::string& robot_id = {}) const;

  /// The newest map received for `robot_id` (empty: the client's), if any.
  std::optional<CostMapReply> latest(const std::string& robot_id = {}) const;
  /// Maps taken so far (the client's robot, or every robot with all_robots).
  std::uint64_t received() const;
  /// Maps of those robots dropped because they are not kMapSize x kMapSize (not counted in
  /// received(), never handed out): a foreign or damaged writer on the topic.
  std::uint64_t malformed() const;
  /// Second deliveries of a DDS sample already taken (same writer, same DDS sequence number),
  /// dropped: the client hands every map out once. Not counted in received().
  std::uint64_t duplicates() const;

  const CostMapClientOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sngnn2d::component
