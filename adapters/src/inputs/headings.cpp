// Headings for people without orientation: velocity, remembered walking heading, group centre,
// facing the robot (inputs/headings.hpp).
#include "sngnn2d/adapters/inputs/headings.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::adapters {

namespace {

constexpr std::string_view kUpdate = "HeadingTracker::update";
constexpr std::size_t kAlone = std::numeric_limits<std::size_t>::max();

void requireFinite(double v, const std::string& field) {
  check::finite<InvalidSceneError>(v, kUpdate, field);
}

}  // namespace

std::string_view toString(HeadingRule rule) {
  switch (rule) {
    case HeadingRule::Velocity:
      return "velocity";
    case HeadingRule::Remembered:
      return "remembered";
    case HeadingRule::GroupCentre:
      return "group centre";
    case HeadingRule::FacingRobot:
      return "facing the robot";
  }
  return "unknown rule";
}

void HeadingTrackerOptions::validate() const {
  constexpr std::string_view where = "HeadingTrackerOptions::validate";
  check::inRange(moving_speed_mps, 0.01, 2.0, where, "moving_speed_mps");
  check::inRange(memory_s, 0.0, 600.0, where, "memory_s");
  check::that(max_names >= 1 && max_names <= 100'000, where, "max_names",
              static_cast<double>(max_names), "must be in [1, 100000]");
  check::inRange(min_centre_distance_m, 0.001, 1.0, where, "min_centre_distance_m");
}

HeadingTracker::HeadingTracker(const HeadingTrackerOptions& options) : options_(options) {
  options_.validate();
}

std::vector<PersonHeading> HeadingTracker::update(
    std::span<const PersonDetection> people, const Point2& robot_position, double stamp_s,
    std::span<const std::vector<std::size_t>> groups) {
  // Check everything before changing anything.
  requireFinite(stamp_s, "stamp_s");
  requireFinite(robot_position.x(), "robot_position.x");
  requireFinite(robot_position.y(), "robot_position.y");
  for (std::size_t k = 0; k < people.size(); ++k) {
    const std::string p = "people[" + std::to_string(k) + "]";
    requireFinite(people[k].position.x(), p + ".position.x");
    requireFinite(people[k].position.y(), p + ".position.y");
    requireFinite(people[k].velocity.x(), p + ".velocity.x");
    requireFinite(people[k].velocity.y(), p + ".velocity.y");
  }
  std::vector<std::size_t> group_of(people.size(), kAlone);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (std::size_t m = 0; m < groups[g].size(); ++m) {
      const std::size_t k = groups[g][m];
      const std::string field = "groups[" + std::to_string(g) + "][" + std::to_string(m) + "]";
      check::that<InvalidSceneError>(
          k < people.size(), kUpdate, field, static_cast<double>(k),
          "is not a person (" + std::to_string(people.size()) + " people)");
      check::that<InvalidSceneError>(
          group_of[k] == kAlone, kUpdate, field, static_cast<double>(k),
          "is already in groups[" + std::to_string(group_of[k]) + "]: groups must not overlap");
      group_of[k] = g;
    }
  }

  // Forget what is too old, or newer than now (time went back).
  std::erase_if(memory_, [&](const auto& entry) {
    const double age = stamp_s - entry.second.stamp_s;
    return age < 0.0 || age > options_.memory_s;
  });

  std::vector<Point2> centre(groups.size(), Point2::Zero());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (std::size_t k : groups[g]) centre[g] += people[k].position;
    if (!groups[g].empty()) centre[g] /= static_cast<double>(groups[g].size());
  }

  std::vector<PersonHeading> out(people.size());
  std::vector<std::pair<const std::string*, double>> walked;  // memory updates, applied after
  for (std::size_t k = 0; k < people.size(); ++k) {
    const PersonDetection& p = people[k];
    PersonHeading& h = out[k];
    if (p.velocity.norm() > options_.moving_speed_mps) {
      h = {wrapAngle(std::atan2(p.velocity.y(), p.velocity.x())), HeadingRule::Velocity};
      ++counts_.velocity;
      if (!p.name.empty()) walked.emplace_back(&p.name, h.yaw);
      continue;
    }
    if (!p.name.empty()) {
      const auto it = memory_.find(p.name);
      if (it != memory_.end()) {
        h = {it->second.yaw, HeadingRule::Remembered};
        ++counts_.remembered;
        continue;
      }
    }
    const std::size_t g = group_of[k];
    if (g != kAlone && groups[g].size() >= 2) {
      const Point2 to_centre = centre[g] - p.position;
      if (to_centre.norm() >= options_.min_centre_distance_m) {
        h = {wrapAngle(std::atan2(to_centre.y(), to_centre.x())), HeadingRule::GroupCentre};
        ++counts_.group_centre;
        continue;
      }
    }
    const Point2 to_robot = robot_position - p.position;
    h = {to_robot.squaredNorm() > 0.0 ? wrapAngle(std::atan2(to_robot.y(), to_robot.x())) : 0.0,
         HeadingRule::FacingRobot};
    ++counts_.facing_robot;
  }

  for (const auto& [name, yaw] : walked) {
    auto it = memory_.find(*name);
    if (it == memory_.end() && memory_.size() >= options_.max_names) {
      // Evict the least recently moving name.
      memory_.erase(std::min_element(
          memory_.begin(), memory_.end(),
          [](const auto& a, const auto& b) { return a.second.stamp_s < b.second.stamp_s; }));
    }
    memory_[*name] = {yaw, stamp_s};
  }
  return out;
}

}  // namespace sngnn2d::adapters
