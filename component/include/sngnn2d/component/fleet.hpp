// Fleet assignment without a coordinator (docs/fleet.md): rendezvous (highest-random-weight)
// hashing of (robot id, node name) over the alive members gives each robot a primary and a backup
// node. Every node that sees the same members computes the same answer; a member joining or
// leaving moves only the robots whose top-two set it enters or leaves (about 1/K of them).
//
// Pure and DDS-free: the component feeds it the alive set its fleet topic reports.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace sngnn2d::component {

/// The weight of `robot` on `node`: a 64-bit hash of both names (FNV-1a over robot, a 0 byte and
/// node, then the splitmix64 finaliser). The same on every machine and build (no std::hash).
std::uint64_t rendezvousWeight(std::string_view robot, std::string_view node) noexcept;

/// The nodes that serve one robot. `backup` is empty when the fleet has one member.
struct FleetAssignment {
  std::string primary;
  std::string backup;
  bool operator==(const FleetAssignment&) const = default;
};

/// The primary (highest weight) and backup (second highest) of `robot` among `members`; ties,
/// which need a 64-bit collision, go to the smaller name. Duplicated names count once.
/// @throws std::invalid_argument when `members` is empty.
FleetAssignment assignRobot(std::string_view robot, const std::vector<std::string>& members);

/// What a node is for one robot.
enum class FleetRole { kNone, kPrimary, kBackup };

/// One robot whose assignment changed with the members.
struct FleetChange {
  std::string robot;
  FleetAssignment before;
  FleetAssignment after;
};

/// A node's view of the fleet: its own name, the alive members, and the robots it has seen, with
/// each one's assignment cached. Not thread-safe (the component guards it with a mutex).
class FleetView {
 public:
  /// `max_known`: at most this many robots are cached (0: no limit). The robot ids come from the
  /// wire, so the node passes its max_robot_ids: past the limit a new robot's assignment is
  /// computed on every call and not cached, and its changes are not reported by setMembers().
  /// @throws std::invalid_argument when `self` is empty.
  explicit FleetView(std::string self, std::size_t max_known = 0);

  const std::string& self() const { return self_; }
  /// The alive members, sorted, self included.
  const std::vector<std::string>& members() const { return members_; }

  /// Replaces the alive members (self is always added; order and duplicates do not matter) and
  /// returns the known robots whose primary or backup changed. Empty names are ignored.
  std::vector<FleetChange> setMembers(std::vector<std::string> members);

  /// The assignment of `robot` (a robot not seen before becomes known while fewer than
  /// max_known are). The reference is valid until the next call. @throws
  /// std::invalid_argument when `robot` is empty.
  const FleetAssignment& assignment(const std::string& robot);
  /// What self is for `robot` (see assignment()).
  FleetRole role(const std::string& robot);

  /// Known robots by self's role now.
  std::size_t count(FleetRole role) const;
  std::size_t knownRobots() const { return robots_.size(); }

 private:
  std::string self_;
  std::size_t max_known_;
  std::vector<std::string> members_;
  std::map<std::string, FleetAssignment> robots_;
  FleetAssignment uncached_;  ///< the last answer for a robot beyond max_known_
};

/// Robots whose primary differs between the two assignments of each change.
std::size_t primaryMoves(const std::vector<FleetChange>& changes);

}  // namespace sngnn2d::component
