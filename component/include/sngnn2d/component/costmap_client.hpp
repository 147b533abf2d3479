// sngnn2d::component::CostMapClient: the client side of the node's native topics, as nav2's
// CostmapSubscriber is for its costmap topic. It publishes KeyedScene_ for one robot id and
// receives that robot's KeyedCostMap_, so a program can ask "the map for this scene" and wait for
// the answer with that sequence number.
//
//   auto participant = sngnn2d::component::makeParticipant(domain, "sngnn2d_participant_localhost");
//   sngnn2d::component::CostMapClient client(*participant, {.robot_id = "robot7"});
//   client.waitForNode(std::chrono::seconds(10));         // the node's reader and writer matched
//   std::optional<CostMapReply> reply = client.request(scene);  // send, wait, retry
//   if (reply) use(reply->cost);                            // robot frame, cost = 1 - acceptability
//
// Every map the node publishes for this robot id is also kept as latest() and handed to an
// optional callback (in the DDS listener thread: keep it short), so the client also serves
// programs that only listen (viewers, benchmarks, soak tests).
//
// Thread safety: request() may be called from several threads; calls are serialised (one
// outstanding scene per client, as the node keeps only the newest scene per robot anyway).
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
class KeyedCostMap_;
}  // namespace sngnn2d_msgs::msg::dds_

namespace sngnn2d::component {

/// A map received for the client's robot.
struct CostMapReply {
  std::uint32_t sequence_number = 0;  ///< the scene's number, echoed by the node
  MapF cost;                          ///< kMapSize x kMapSize, robot frame, cost in [0, 1]
  double latency_us = -1.0;           ///< scene stamp to arrival [us]; -1 when not measurable
  std::shared_ptr<const sngnn2d_msgs::msg::dds_::KeyedCostMap_> message;  ///< as received
};

struct CostMapClientOptions {
  std::string robot_id = "client";     ///< key of the scenes sent and the maps taken
  std::string frame_id = "base_link";  ///< header.frame_id of the scenes sent (robot frame)
  std::string scene_topic = "sngnn2d/scene";      ///< the node's native scene topic
  std::string costmap_topic = "sngnn2d/costmap";  ///< the node's native map topic
  /// QoS profiles of qos/sngnn2d_qos.xml (must be loaded) the writer and reader start from;
  /// empty: Fast DDS's defaults. The scene writer is made reliable whatever the profile says.
  std::string scene_writer_profile = "sngnn2d_scene_reader";
  std::string costmap_reader_profile = "sngnn2d_costmap_writer";
  /// How long request() waits for the answer to one scene before sending it again [s], and how
  /// many times it sends it. The node keeps only the newest scene per robot and may drop a scene
  /// that arrives while it is busy, so a lost answer is normal under load, not an error.
  double reply_timeout_s = 1.0;
  int attempts = 5;
};

class CostMapClient {
 public:
  using Callback = std::function<void(const CostMapReply&)>;

  /// Creates a publisher, a subscriber, the two topics (registering the keyed types if needed)
  /// and the writer and reader in `participant`, which must outlive the client.
  /// @throws ConfigError for unusable options (empty robot id, attempts < 1, timeout <= 0);
  ///         DdsError when Fast DDS refuses an entity (everything created is deleted).
  CostMapClient(eprosima::fastdds::dds::DomainParticipant& participant,
                CostMapClientOptions options = {}, Callback on_map = nullptr);
  ~CostMapClient();
  CostMapClient(const CostMapClient&) = delete;
  CostMapClient& operator=(const CostMapClient&) = delete;

  /// Waits until the scene writer and the map reader have each matched at least one node.
  /// @return false when `timeout` passed first.
  bool waitForNode(std::chrono::milliseconds timeout) const;

  /// Publishes `scene` (robot frame) with a new sequence number and waits for the map with that
  /// number; sends it again with a new number after reply_timeout_s, `attempts` times in all.
  /// @return the map, or std::nullopt when no answer came after every attempt.
  /// @throws DdsError when the writer refuses the sample.
  std::optional<CostMapReply> request(const Scene& scene);

  /// Publishes `scene` with the next sequence number and returns that number, without waiting.
  std::uint32_t send(const Scene& scene);

  /// Waits for the map answering `sequence_number` (or a later one); std::nullopt on timeout.
  std::optional<CostMapReply> waitFor(std::uint32_t sequence_number,
                                      std::chrono::milliseconds timeout) const;

  /// The newest map received for this robot, if any.
  std::optional<CostMapReply> latest() const;
  /// Maps received for this robot so far.
  std::uint64_t received() const;

  const CostMapClientOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sngnn2d::component
