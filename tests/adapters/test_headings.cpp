// Headings for people without orientation (inputs/headings.hpp): each rule, their order, the
// memory's time and name bounds, the counts, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sngnn2d/adapters/inputs/headings.hpp"
#include "sngnn2d/errors.hpp"

namespace ad = sngnn2d::adapters;
using ad::HeadingRule;
using sngnn2d::Point2;

namespace {

constexpr double kPi = std::numbers::pi;

ad::PersonDetection person(std::string name, double x, double y, double vx = 0.0, double vy = 0.0) {
  return {std::move(name), Point2(x, y), Point2(vx, vy)};
}

// "p3": appended, not "p" + to_string (GCC 12 warns falsely about the latter, -Wrestrict).
std::string named(const char* prefix, int k) {
  std::string s(prefix);
  s += std::to_string(k);
  return s;
}

using People = std::vector<ad::PersonDetection>;
using Groups = std::vector<std::vector<std::size_t>>;

}  // namespace

TEST(HeadingTracker, AWalkerFacesTheWayTheyWalk) {
  ad::HeadingTracker t;
  const auto h = t.update(People{person("a", 2, 0, 0.0, 0.5), person("b", 1, 1, -0.3, -0.3)},
                          Point2(0, 0), 1.0);
  EXPECT_EQ(h[0].rule, HeadingRule::Velocity);
  EXPECT_NEAR(h[0].yaw, kPi / 2, 1e-12);
  EXPECT_EQ(h[1].rule, HeadingRule::Velocity);
  EXPECT_NEAR(h[1].yaw, -3 * kPi / 4, 1e-12);
  // The threshold is strict: 0.1 m/s is standing, a hair above is walking.
  const auto slow = t.update(People{person("", 2, 0, 0.1, 0.0), person("", 2, 0, 0.1001, 0.0)},
                             Point2(0, 0), 2.0);
  EXPECT_EQ(slow[0].rule, HeadingRule::FacingRobot);
  EXPECT_EQ(slow[1].rule, HeadingRule::Velocity);
  // Straight along -x gives pi, not -pi.
  EXPECT_DOUBLE_EQ(t.update(People{person("", 0, 0, -1.0, -0.0)}, Point2(5, 5), 3.0)[0].yaw, kPi);
}

TEST(HeadingTracker, SomeoneWhoStopsKeepsTheirWalkingHeadingForTenSeconds) {
  ad::HeadingTracker t;
  t.update(People{person("alice", 1, 1, 0.4, 0.3)}, Point2(0, 0), 100.0);
  const double walked = std::atan2(0.3, 0.4);
  // Standing, 5 s later, in a spot where facing the robot would give another answer.
  auto h = t.update(People{person("alice", 3, 1)}, Point2(0, 0), 105.0);
  EXPECT_EQ(h[0].rule, HeadingRule::Remembered);
  EXPECT_NEAR(h[0].yaw, walked, 1e-12);
  // Exactly 10 s after the last step: still remembered; beyond: facing the robot.
  EXPECT_EQ(t.update(People{person("alice", 3, 1)}, Point2(0, 0), 110.0)[0].rule,
            HeadingRule::Remembered);
  h = t.update(People{person("alice", 3, 1)}, Point2(0, 0), 110.5);
  EXPECT_EQ(h[0].rule, HeadingRule::FacingRobot);
  EXPECT_NEAR(h[0].yaw, std::atan2(-1.0, -3.0), 1e-12);
  EXPECT_EQ(t.rememberedNames(), 0U);
  // Other names and anonymous people do not share a memory.
  t.update(People{person("bob", 0, 2, 0.0, -1.0), person("", 0, 3, 1.0, 0.0)}, Point2(0, 0), 111);
  h = t.update(People{person("alice", 3, 1), person("", 0, 3)}, Point2(0, 0), 112);
  EXPECT_EQ(h[0].rule, HeadingRule::FacingRobot);
  EXPECT_EQ(h[1].rule, HeadingRule::FacingRobot);
  EXPECT_EQ(t.rememberedNames(), 1U);  // bob only
}

TEST(HeadingTracker, AGroupFacesItsCentre) {
  ad::HeadingTracker t;
  // Two people chatting 2 m apart, and a triangle of three.
  const People people{person("a", 2, 0), person("b", 2, 2), person("c", 5, 0),
                      person("d", 7, 0), person("e", 6, 2), person("alone", -1, -1)};
  const Groups groups{{0, 1}, {2, 3, 4}};
  const auto h = t.update(people, Point2(0, 0), 1.0, groups);
  EXPECT_EQ(h[0].rule, HeadingRule::GroupCentre);
  EXPECT_NEAR(h[0].yaw, kPi / 2, 1e-12);   // a faces b
  EXPECT_NEAR(h[1].yaw, -kPi / 2, 1e-12);  // b faces a
  const Point2 centre(6.0, 2.0 / 3.0);
  for (std::size_t k : {2U, 3U, 4U}) {
    const Point2 d = centre - people[k].position;
    EXPECT_EQ(h[k].rule, HeadingRule::GroupCentre);
    EXPECT_NEAR(h[k].yaw, std::atan2(d.y(), d.x()), 1e-12);
  }
  // Not in any group (a group of one): facing the robot.
  EXPECT_EQ(h[5].rule, HeadingRule::FacingRobot);
  EXPECT_NEAR(h[5].yaw, kPi / 4, 1e-12);
  // A group of one listed explicitly is the same.
  EXPECT_EQ(t.update(People{person("x", 1, 0)}, Point2(0, 0), 2.0, Groups{{0}})[0].rule,
            HeadingRule::FacingRobot);
  // Someone standing at the centre of their group has nothing to face: the robot.
  const auto mid = t.update(People{person("l", -1, 0), person("m", 0, 0.01), person("r", 1, 0)},
                            Point2(0, 5), 3.0, Groups{{0, 1, 2}});
  EXPECT_EQ(mid[1].rule, HeadingRule::FacingRobot);
  EXPECT_NEAR(mid[1].yaw, kPi / 2, 1e-12);
}

TEST(HeadingTracker, FacingTheRobotUsesTheRobotPositionInTheFixedFrame) {
  ad::HeadingTracker t;
  const auto h = t.update(People{person("", 10, 5)}, Point2(10, 8), 1.0);
  EXPECT_EQ(h[0].rule, HeadingRule::FacingRobot);
  EXPECT_NEAR(h[0].yaw, kPi / 2, 1e-12);
  EXPECT_EQ(t.update(People{person("", 10, 8)}, Point2(10, 8), 1.0)[0].yaw, 0.0);
}

TEST(HeadingTracker, RulesApplyInOrder) {
  ad::HeadingTracker t;
  t.update(People{person("carol", 0, 0, 0.0, -0.5)}, Point2(0, 0), 1.0);  // walks towards -y
  // carol, now standing in a group, keeps her walking heading (b before c); dave, walking in the
  // same group, follows his velocity (a before c).
  const auto h = t.update(People{person("carol", 0, 0), person("dave", 0, 1, 0.5, 0.0)},
                          Point2(0, 0), 2.0, Groups{{0, 1}});
  EXPECT_EQ(h[0].rule, HeadingRule::Remembered);
  EXPECT_NEAR(h[0].yaw, -kPi / 2, 1e-12);
  EXPECT_EQ(h[1].rule, HeadingRule::Velocity);
  EXPECT_NEAR(h[1].yaw, 0.0, 1e-12);
  // A set decides on the memory as it was before the set: the order of people does not matter.
  const auto same =
      t.update(People{person("erin", 0, 0), person("erin", 1, 0, 0.0, 1.0)}, Point2(5, 0), 3.0);
  EXPECT_EQ(same[0].rule, HeadingRule::FacingRobot);
  const auto swapped =
      t.update(People{person("fay", 1, 0, 0.0, 1.0), person("fay", 0, 0)}, Point2(5, 0), 3.0);
  EXPECT_EQ(swapped[1].rule, HeadingRule::FacingRobot);
}

TEST(HeadingTracker, CountsEachKindOfGuess) {
  ad::HeadingTracker t;
  t.update(People{person("a", 1, 0, 1, 0), person("b", 2, 0), person("c", 3, 0), person("d", 4, 0)},
           Point2(0, 0), 1.0, Groups{{2, 3}});
  t.update(People{person("a", 1, 0)}, Point2(0, 0), 2.0);
  const ad::HeadingCounts expected{1, 1, 2, 1};
  EXPECT_EQ(t.counts(), expected);
  EXPECT_EQ(t.counts().total(), 5U);
  t.clear();  // forgets names, not counts
  EXPECT_EQ(t.rememberedNames(), 0U);
  EXPECT_EQ(t.counts(), expected);
}

TEST(HeadingTracker, MemoryIsBoundedInNamesAndTime) {
  ad::HeadingTrackerOptions o;
  o.max_names = 3;
  ad::HeadingTracker t(o);
  for (int k = 0; k < 5; ++k) {
    t.update(People{person(named("p", k), 0, 0, 1, 0)}, Point2(9, 9), 1.0 + k);
    EXPECT_LE(t.rememberedNames(), 3U);
  }
  EXPECT_EQ(t.rememberedNames(), 3U);
  // p0 and p1 (the least recently moving) were evicted; p2 .. p4 remain.
  auto h = t.update(
      People{person("p0", 0, 0), person("p1", 0, 0), person("p2", 0, 0), person("p4", 0, 0)},
      Point2(9, 9), 6.0);
  EXPECT_EQ(h[0].rule, HeadingRule::FacingRobot);
  EXPECT_EQ(h[1].rule, HeadingRule::FacingRobot);
  EXPECT_EQ(h[2].rule, HeadingRule::Remembered);
  EXPECT_EQ(h[3].rule, HeadingRule::Remembered);
  // A flood of walking names keeps the bound.
  for (int k = 0; k < 1000; ++k) {
    t.update(People{person(named("n", k), 0, 0, 1, 0)}, Point2(9, 9), 7.0);
  }
  EXPECT_EQ(t.rememberedNames(), 3U);
  // Time: everything is forgotten memory_s after its last step.
  t.update(People{}, Point2(0, 0), 7.0 + 10.01);
  EXPECT_EQ(t.rememberedNames(), 0U);
  // Time going back (a bag restarts) forgets memories from the "future".
  t.update(People{person("q", 0, 0, 1, 0)}, Point2(0, 0), 500.0);
  EXPECT_EQ(t.update(People{person("q", 0, 0)}, Point2(3, 0), 20.0)[0].rule,
            HeadingRule::FacingRobot);
  // memory_s = 0: nothing outlives its stamp.
  ad::HeadingTrackerOptions never;
  never.memory_s = 0.0;
  ad::HeadingTracker n(never);
  n.update(People{person("r", 0, 0, 1, 0)}, Point2(0, 0), 1.0);
  EXPECT_EQ(n.update(People{person("r", 0, 0)}, Point2(3, 0), 1.5)[0].rule,
            HeadingRule::FacingRobot);
}

TEST(HeadingTracker, BadInputIsRefusedAndChangesNothing) {
  ad::HeadingTracker t;
  t.update(People{person("a", 0, 0, 1, 0)}, Point2(0, 0), 1.0);
  const ad::HeadingCounts before = t.counts();
  try {
    t.update(People{person("a", 0, 0), person("b", 1, 1), person("c", 2, 2)}, Point2(0, 0), 2.0,
             Groups{{0, 1}, {7}});
    FAIL() << "an index beyond the people must be refused";
  } catch (const sngnn2d::InvalidSceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "HeadingTracker::update: groups[1][0] = 7 is not a person (3 people)");
  }
  EXPECT_THROW(t.update(People{person("a", 0, 0), person("b", 1, 1)}, Point2(0, 0), 2.0,
                        Groups{{0, 1}, {1}}),
               sngnn2d::InvalidSceneError);
  EXPECT_THROW(t.update(People{person("a", std::nan(""), 0)}, Point2(0, 0), 2.0),
               sngnn2d::InvalidSceneError);
  EXPECT_THROW(t.update(People{person("a", 0, 0, INFINITY, 0)}, Point2(0, 0), 2.0),
               sngnn2d::InvalidSceneError);
  EXPECT_THROW(t.update(People{}, Point2(0, 0), std::nan("")), sngnn2d::InvalidSceneError);
  EXPECT_EQ(t.counts(), before);
  EXPECT_EQ(t.rememberedNames(), 1U);

  ad::HeadingTrackerOptions o;
  o.moving_speed_mps = 0.0;
  EXPECT_THROW(ad::HeadingTracker{o}, sngnn2d::ConfigError);
  o = {};
  o.max_names = 0;
  EXPECT_THROW(ad::HeadingTracker{o}, sngnn2d::ConfigError);
  EXPECT_EQ(ad::toString(HeadingRule::GroupCentre), "group centre");
}
