// Headings for people without orientation (docs/adapters.md, "Inputs from a ROS 2 robot").
// people_msgs/Person carries a name, a position and a velocity, no orientation; the engine needs
// a heading per human. HeadingTracker gives each detected person one, by the first rule that
// applies:
//   (a) Velocity     the direction of the velocity, when the speed exceeds moving_speed_mps
//                    (0.1 m/s);
//   (b) Remembered   the last heading rule (a) gave the same non-empty `name`, if it is at most
//                    memory_s (10 s) old (someone who stopped keeps facing the way they walked);
//   (c) GroupCentre  facing the centre (mean position) of the person's group, for a group of two
//                    or more given by the caller (e.g. the interaction detector's partition);
//   (d) FacingRobot  facing the robot.
//
// Frame: positions, velocities and the robot position are in ONE fixed frame F (map or odom, the
// same on every call), and the headings come back in F. The memory of rule (b) is kept in F, so it
// stays right while the robot turns; a robot-frame memory would turn with the robot. For the
// engine's robot frame: yaw_robot = wrapAngle(yaw_F - robot_yaw_F), and rotate the velocity by
// -robot_yaw_F. (Robot-frame input works too when the robot does not turn between messages, with
// robot_position (0, 0).)
//
//   sngnn2d::adapters::HeadingTracker headings;                       // one per robot
//   auto h = headings.update(people_in_map, robot_xy_in_map, stamp_s, groups);
//   human.yaw = sngnn2d::wrapAngle(h[k].yaw - robot_yaw_in_map);
//   status.heading_guesses = headings.counts();
//
// Not internally locked: one tracker per robot, used from one thread (or locked by the caller).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d::adapters {

/// One person of a people_msgs/People message, in the fixed frame F.
struct PersonDetection {
  std::string name;                  ///< Person.name; empty: anonymous, never remembered
  Point2 position = Point2::Zero();  ///< [m] in F
  Point2 velocity = Point2::Zero();  ///< [m/s] in F
};

/// Which rule gave a heading.
enum class HeadingRule : std::uint8_t { Velocity, Remembered, GroupCentre, FacingRobot };

/// Name of a rule ("velocity", "remembered", "group centre", "facing the robot").
std::string_view toString(HeadingRule rule);

/// The heading of one person and the rule that gave it.
struct PersonHeading {
  /// [rad] in F, counter-clockwise from F's +x, in (-pi, pi]; facing the robot from the robot's
  /// own position gives 0.
  double yaw = 0.0;
  HeadingRule rule = HeadingRule::FacingRobot;
};

/// How many headings each rule gave since the tracker was made (the component reports them).
struct HeadingCounts {
  std::uint64_t velocity = 0;
  std::uint64_t remembered = 0;
  std::uint64_t group_centre = 0;
  std::uint64_t facing_robot = 0;
  std::uint64_t total() const { return velocity + remembered + group_centre + facing_robot; }
  friend bool operator==(const HeadingCounts&, const HeadingCounts&) = default;
};

/// Thresholds and bounds of a HeadingTracker. Validate with validate() (the constructor does).
struct HeadingTrackerOptions {
  /// Speeds strictly above this give rule (a) [m/s]; 0.01 .. 2.
  double moving_speed_mps = 0.1;
  /// How long a walking heading is remembered after the last time rule (a) gave it [s]; 0 .. 600
  /// (0: forgotten as soon as the stamp moves on).
  double memory_s = 10.0;
  /// Most names remembered; a new name beyond this evicts the least recently moving one.
  /// 1 .. 100'000.
  std::size_t max_names = 256;
  /// A person closer than this to their group's centre has no direction to face it: rule (d)
  /// [m]; 0.001 .. 1.
  double min_centre_distance_m = 0.05;

  /// @throws ConfigError naming the field and the value, e.g.
  ///         "HeadingTrackerOptions::validate: memory_s = -1 must be in [0, 600]".
  void validate() const;
};

/// Headings for one robot's people, with the memory of rule (b). See the top of this header.
class HeadingTracker {
 public:
  /// @throws ConfigError when the options are invalid.
  explicit HeadingTracker(const HeadingTrackerOptions& options = {});

  /// One heading per person, in the order of `people`.
  /// @param people          one detection set (one people_msgs/People message), in F.
  /// @param robot_position  the robot in F [m] (rule (d)).
  /// @param stamp_s         the detections' time [s] (the message's header.stamp): the memory's
  ///                        clock. A memory newer than stamp_s (time went back: a bag restarted)
  ///                        is forgotten.
  /// @param groups          a partition of the people: each inner list holds indices into
  ///                        `people` of one group; people in no list are alone (a group of one).
  /// Memory updates (rule (a) results) take effect after the whole set is decided, so that the
  /// order of `people` does not matter.
  /// @throws InvalidSceneError (nothing changed) when a position, velocity or stamp_s is not
  ///         finite, or a group index is out of range or listed twice; the message names it,
  ///         e.g. "HeadingTracker::update: groups[1][0] = 7 is not a person (3 people)".
  std::vector<PersonHeading> update(std::span<const PersonDetection> people,
                                    const Point2& robot_position, double stamp_s,
                                    std::span<const std::vector<std::size_t>> groups = {});

  /// Headings given by each rule so far.
  const HeadingCounts& counts() const { return counts_; }
  /// Names remembered now (at most max_names).
  std::size_t rememberedNames() const { return memory_.size(); }
  /// Forgets every remembered heading (the counts stay).
  void clear() { memory_.clear(); }

  const HeadingTrackerOptions& options() const { return options_; }

 private:
  struct Memory {
    double yaw = 0.0;
    double stamp_s = 0.0;  ///< last time rule (a) gave this name its heading
  };

  HeadingTrackerOptions options_;
  std::unordered_map<std::string, Memory> memory_;
  HeadingCounts counts_;
};

}  // namespace sngnn2d::adapters
