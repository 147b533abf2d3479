// Rendezvous hashing of robots over the fleet's alive members (fleet.hpp, docs/fleet.md).
#include "sngnn2d/component/fleet.hpp"

#include <algorithm>
#include <stdexcept>

namespace sngnn2d::component {

namespace {

constexpr std::uint64_t kFnvOffset = 14695981039346656037ULL;
constexpr std::uint64_t kFnvPrime = 1099511628211ULL;

std::uint64_t fnv(std::uint64_t h, std::string_view s) noexcept {
  for (const char c : s) {
    h ^= static_cast<std::uint8_t>(c);
    h *= kFnvPrime;
  }
  return h;
}

// splitmix64's finaliser: FNV-1a alone mixes the last bytes poorly (names ending in digits).
std::uint64_t mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Whether (wa, a) ranks before (wb, b): higher weight first, then the smaller name.
bool ranksBefore(std::uint64_t wa, const std::string& a, std::uint64_t wb, const std::string& b) {
  return wa != wb ? wa > wb : a < b;
}

}  // namespace

std::uint64_t rendezvousWeight(std::string_view robot, std::string_view node) noexcept {
  std::uint64_t h = fnv(kFnvOffset, robot);
  h ^= 0;
  h *= kFnvPrime;  // the 0 byte between the names: ("ab", "c") and ("a", "bc") differ
  return mix(fnv(h, node));
}

FleetAssignment assignRobot(std::string_view robot, const std::vector<std::string>& members) {
  if (members.empty()) throw std::invalid_argument("assignRobot: the fleet has no members");
  const std::string* first = nullptr;
  const std::string* second = nullptr;
  std::uint64_t w1 = 0, w2 = 0;
  for (const auto& m : members) {
    if ((first != nullptr && m == *first) || (second != nullptr && m == *second)) continue;
    const std::uint64_t w = rendezvousWeight(robot, m);
    if (first == nullptr || ranksBefore(w, m, w1, *first)) {
      second = first;
      w2 = w1;
      first = &m;
      w1 = w;
    } else if (second == nullptr || ranksBefore(w, m, w2, *second)) {
      second = &m;
      w2 = w;
    }
  }
  return {*first, second != nullptr ? *second : std::string()};
}

FleetView::FleetView(std::string self, std::size_t max_known)
    : self_(std::move(self)), max_known_(max_known) {
  if (self_.empty()) throw std::invalid_argument("FleetView: the node name is empty");
  members_ = {self_};
}

std::vector<FleetChange> FleetView::setMembers(std::vector<std::string> members) {
  members.push_back(self_);
  members.erase(std::remove(members.begin(), members.end(), std::string()), members.end());
  std::sort(members.begin(), members.end());
  members.erase(std::unique(members.begin(), members.end()), members.end());
  std::vector<FleetChange> changes;
  if (members == members_) return changes;
  members_ = std::move(members);
  for (auto& [robot, a] : robots_) {
    FleetAssignment now = assignRobot(robot, members_);
    if (now != a) {
      changes.push_back({robot, a, now});
      a = std::move(now);
    }
  }
  return changes;
}

const FleetAssignment& FleetView::assignment(const std::string& robot) {
  if (robot.empty()) throw std::invalid_argument("FleetView: the robot id is empty");
  auto it = robots_.find(robot);
  if (it != robots_.end()) return it->second;
  if (max_known_ != 0 && robots_.size() >= max_known_) {
    uncached_ = assignRobot(robot, members_);
    return uncached_;
  }
  return robots_.emplace(robot, assignRobot(robot, members_)).first->second;
}

FleetRole FleetView::role(const std::string& robot) {
  const FleetAssignment& a = assignment(robot);
  if (a.primary == self_) return FleetRole::kPrimary;
  if (a.backup == self_) return FleetRole::kBackup;
  return FleetRole::kNone;
}

std::size_t FleetView::count(FleetRole role) const {
  std::size_t n = 0;
  for (const auto& [robot, a] : robots_) {
    const FleetRole r = a.primary == self_  ? FleetRole::kPrimary
                        : a.backup == self_ ? FleetRole::kBackup
                                            : FleetRole::kNone;
    if (r == role) ++n;
  }
  return n;
}

std::size_t primaryMoves(const std::vector<FleetChange>& changes) {
  return static_cast<std::size_t>(
      std::count_if(changes.begin(), changes.end(),
                    [](const FleetChange& c) { return c.before.primary != c.after.primary; }));
}

}  // namespace sngnn2d::component
