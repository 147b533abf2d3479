// TF buffer (inputs/tf_buffer.hpp): REP 105 chains, interpolation, static and dynamic edges, the
// errors tf2 reports, the history bounds.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>

#include "sngnn2d/adapters/inputs/tf_buffer.hpp"
#include "sngnn2d/errors.hpp"

namespace ad = sngnn2d::adapters;
using ad::TfErrorKind;

namespace {

constexpr double kPi = std::numbers::pi;

ad::TfTimeNs sec(double s) {
  return ad::tfTimeFromSeconds(s);
}

Eigen::Quaterniond yawQ(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

ad::TransformStamped tf(const std::string& parent, const std::string& child, double t, double x,
                        double y, double yaw, double z = 0.0) {
  return {parent, child, sec(t), Eigen::Vector3d(x, y, z), yawQ(yaw)};
}

double yawOf(const Eigen::Isometry3d& t) {
  return ad::planarPose(t).yaw;
}

// REP 105: map -> odom (non-identity, as a localiser publishes it: dynamic, constant here) and a
// moving odom -> base_link: at 100 s at the odom origin facing +x, at 102 s at (2, 0) facing +y.
void fillRep105(ad::TfBuffer& b) {
  const std::vector<ad::TransformStamped> map_odom{tf("map", "odom", 99.0, 1.0, 2.0, 0.5),
                                                   tf("map", "odom", 105.0, 1.0, 2.0, 0.5)};
  EXPECT_EQ(b.insert(map_odom, false).stored, 2U);
  const std::vector<ad::TransformStamped> odom_base{tf("odom", "base_link", 100.0, 0, 0, 0),
                                                    tf("odom", "base_link", 102.0, 2, 0, kPi / 2)};
  EXPECT_EQ(b.insert(odom_base, false).stored, 2U);
}

}  // namespace

TEST(TfBuffer, Rep105ChainAtAnInterpolatedTimeMatchesTheHandComputedPose) {
  ad::TfBuffer b;
  fillRep105(b);
  // At 101 s odom -> base_link is halfway: (1, 0), yaw pi/4. In the map: (1, 2) + R(0.5) (1, 0),
  // yaw 0.5 + pi/4.
  const Eigen::Isometry3d map_base = b.lookup("map", "base_link", sec(101.0));
  const sngnn2d::Pose2D p = ad::planarPose(map_base);
  EXPECT_NEAR(p.x, 1.0 + std::cos(0.5), 1e-12);
  EXPECT_NEAR(p.y, 2.0 + std::sin(0.5), 1e-12);
  EXPECT_NEAR(p.yaw, 0.5 + kPi / 4, 1e-12);
  // The inverse direction, against the numbers tf2's BufferCore (libtf2 0.7.6) printed for the same
  // chain: translation (-2.90775, 1.10358, 0), quaternion (0, 0, -0.599358, 0.800481).
  const Eigen::Isometry3d base_map = b.lookup("base_link", "map", sec(101.0));
  EXPECT_NEAR(base_map.translation().x(), -2.90775, 1e-5);
  EXPECT_NEAR(base_map.translation().y(), 1.10358, 1e-5);
  EXPECT_NEAR(base_map.translation().z(), 0.0, 1e-12);
  const Eigen::Quaterniond q(base_map.rotation());
  EXPECT_NEAR(std::abs(q.z()), 0.599358, 1e-6);
  EXPECT_NEAR(std::abs(q.w()), 0.800481, 1e-6);
  EXPECT_LT(q.z() * q.w(), 0.0);  // a negative yaw
  EXPECT_TRUE((base_map * map_base).isApprox(Eigen::Isometry3d::Identity(), 1e-12));
}

TEST(TfBuffer, APersonInTheMapLandsWhereTheHandComputationPutsHimInBaseLink) {
  ad::TfBuffer b;
  fillRep105(b);
  // At 102 s the robot is at odom (2, 0) facing odom +y; odom is at map (1, 2) turned by 0.5 rad.
  // Robot in the map: (1 + 2 cos 0.5, 2 + 2 sin 0.5), yaw 0.5 + pi/2. A person 1.5 m ahead and
  // 0.5 m to the left of the robot is at robot + R(yaw) (1.5, 0.5) in the map.
  const double rx = 1.0 + 2.0 * std::cos(0.5);
  const double ry = 2.0 + 2.0 * std::sin(0.5);
  const double yaw = 0.5 + kPi / 2;
  const Eigen::Vector3d person_map(rx + std::cos(yaw) * 1.5 - std::sin(yaw) * 0.5,
                                   ry + std::sin(yaw) * 1.5 + std::cos(yaw) * 0.5, 0.0);
  const Eigen::Vector3d person_base = b.lookup("base_link", "map", sec(102.0)) * person_map;
  EXPECT_NEAR(person_base.x(), 1.5, 1e-12);
  EXPECT_NEAR(person_base.y(), 0.5, 1e-12);
  EXPECT_NEAR(person_base.z(), 0.0, 1e-12);
  // The same person given in odom: odom -> base_link alone.
  const Eigen::Vector3d person_odom = b.lookup("odom", "map", sec(102.0)) * person_map;
  EXPECT_TRUE((b.lookup("base_link", "odom", sec(102.0)) * person_odom).isApprox(person_base));
}

TEST(TfBuffer, InterpolationIsLinearInTranslationAndSlerpInRotation) {
  ad::TfBuffer b;
  // About x (not z): slerp and a normalised linear blend differ away from the middle.
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(170.0 * kPi / 180.0, Eigen::Vector3d::UnitX()));
  const std::vector<ad::TransformStamped> samples{
      {"a", "b", sec(10.0), Eigen::Vector3d(0, 0, 0), q0},
      {"a", "b", sec(14.0), Eigen::Vector3d(4, -8, 2), q1}};
  b.insert(samples, false);
  const Eigen::Isometry3d half = b.lookup("a", "b", sec(12.0));
  EXPECT_TRUE(half.translation().isApprox(Eigen::Vector3d(2, -4, 1), 1e-12));
  const Eigen::AngleAxisd half_rot(half.rotation());
  EXPECT_NEAR(half_rot.angle(), 85.0 * kPi / 180.0, 1e-9);
  EXPECT_TRUE(half_rot.axis().isApprox(Eigen::Vector3d::UnitX(), 1e-9));
  // A quarter of the way: slerp gives 42.5 degrees; a normalised linear blend would give 26.9.
  const Eigen::Isometry3d quarter = b.lookup("a", "b", sec(11.0));
  EXPECT_TRUE(quarter.translation().isApprox(Eigen::Vector3d(1, -2, 0.5), 1e-12));
  EXPECT_NEAR(Eigen::AngleAxisd(quarter.rotation()).angle(), 42.5 * kPi / 180.0, 1e-9);
  // Exact stamps give the samples themselves.
  EXPECT_TRUE(b.lookup("a", "b", sec(14.0)).isApprox(ad::makeIsometry({4, -8, 2}, q1), 1e-12));
  EXPECT_TRUE(b.lookup("a", "b", sec(10.0)).isApprox(Eigen::Isometry3d::Identity(), 1e-12));
}

TEST(TfBuffer, LateSamplesAreInsertedInTimeOrder) {
  ad::TfBuffer b;
  b.insert(tf("odom", "base_link", 102.0, 2, 0, 0), false);
  b.insert(tf("odom", "base_link", 100.0, 0, 0, 0), false);  // arrives late
  EXPECT_NEAR(b.lookup("odom", "base_link", sec(101.5)).translation().x(), 1.5, 1e-12);
}

TEST(TfBuffer, StaticAndDynamicEdgesMix) {
  ad::TfBuffer b;
  fillRep105(b);
  // A laser 0.2 m ahead of base_link, 0.3 m up, turned to face the robot's left (static).
  b.insert(tf("base_link", "laser", 0.0, 0.2, 0.0, kPi / 2, 0.3), true);
  // A person 1 m in front of the laser: 1 m to the robot's left, 0.2 m ahead, at laser height.
  const auto r = b.tryLookup("base_link", "laser", sec(101.0));
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE((r.transform * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0.2, 1.0, 0.3)));
  // Static edges hold at any time, also far outside every dynamic history.
  EXPECT_TRUE(b.tryLookup("laser", "base_link", sec(1e6)).ok());
  // laser -> map goes through both dynamic edges: only their history limits the time.
  const Eigen::Isometry3d map_laser = b.lookup("map", "laser", sec(101.0));
  const Eigen::Isometry3d expected = b.lookup("map", "base_link", sec(101.0)) * r.transform;
  EXPECT_TRUE(map_laser.isApprox(expected, 1e-12));
  EXPECT_EQ(b.tryLookup("map", "laser", sec(120.0)).error_kind, TfErrorKind::ExtrapolationFuture);
}

TEST(TfBuffer, StaticSamplesMergeByChildFrame) {
  ad::TfBuffer b;
  // Two /tf_static publishers, one sample each; then the first republishes one of its frames.
  const std::vector<ad::TransformStamped> robot{tf("base_link", "laser", 0, 0.2, 0, 0),
                                                tf("base_link", "camera", 0, 0.1, 0, 0)};
  const std::vector<ad::TransformStamped> building{tf("map", "floor2", 0, 0, 0, 0)};
  b.insert(robot, true);
  b.insert(building, true);
  EXPECT_EQ(b.frameCount(), 3U);
  b.insert(tf("base_link", "laser", 0, 0.5, 0, 0), true);
  EXPECT_EQ(b.frameCount(), 3U);
  EXPECT_NEAR(b.lookup("base_link", "laser", ad::kLatestTime).translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(b.lookup("base_link", "camera", ad::kLatestTime).translation().x(), 0.1, 1e-12);
  EXPECT_TRUE(b.hasFrame("floor2"));
  EXPECT_EQ(b.frames(),
            (std::vector<std::string>{"base_link", "camera", "floor2", "laser", "map"}));
}

TEST(TfBuffer, TimeZeroIsTheLatestCommonTime) {
  ad::TfBuffer b;
  fillRep105(b);  // map -> odom up to 105 s, odom -> base_link up to 102 s
  const auto r = b.tryLookup("map", "base_link", ad::kLatestTime);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.stamp_ns, sec(102.0));
  EXPECT_TRUE(r.transform.isApprox(b.lookup("map", "base_link", sec(102.0)), 1e-12));
  // Only odom -> base_link on this path.
  EXPECT_EQ(b.tryLookup("odom", "base_link", ad::kLatestTime).stamp_ns, sec(102.0));
  // map -> odom alone has data up to 105 s.
  EXPECT_EQ(b.tryLookup("odom", "map", ad::kLatestTime).stamp_ns, sec(105.0));
  // A static-only path has no time: 0, as tf2.
  b.insert(tf("base_link", "laser", 0, 0.2, 0, 0), true);
  const auto s = b.tryLookup("laser", "base_link", ad::kLatestTime);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.stamp_ns, 0);
}

TEST(TfBuffer, SameFrameIsTheIdentityAtAnyTimeEvenWithoutTfAsInTf2) {
  ad::TfBuffer b;
  fillRep105(b);
  const auto r = b.tryLookup("odom", "odom", sec(5000.0));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.transform.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(r.stamp_ns, sec(5000.0));
  // At time 0: stamped with the newest sample of the frame's own edge (tf2 does the same).
  EXPECT_EQ(b.tryLookup("base_link", "base_link", ad::kLatestTime).stamp_ns, sec(102.0));
  EXPECT_EQ(b.tryLookup("map", "map", ad::kLatestTime).stamp_ns, 0);  // a root
  // People published in base_link by a robot that publishes no TF at all.
  ad::TfBuffer empty;
  EXPECT_TRUE(empty.tryLookup("base_link", "base_link", sec(1.0)).ok());
  // Invalid ids are refused even then (stricter than tf2, which skips every check here).
  EXPECT_EQ(empty.tryLookup("/base_link", "/base_link", sec(1.0)).error_kind,
            TfErrorKind::InvalidFrameId);
}

TEST(TfBuffer, UnknownFrameIsNamed) {
  ad::TfBuffer b;
  fillRep105(b);
  const auto r = b.tryLookup("base_link", "people_tracker", sec(101.0));
  ASSERT_EQ(r.error_kind, TfErrorKind::UnknownFrame);
  EXPECT_NE(r.error.find("'people_tracker' (source_frame)"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("known frames: base_link, map, odom"), std::string::npos) << r.error;
  try {
    b.lookup("nowhere", "map", sec(101.0));
    FAIL() << "lookup of an unknown frame must throw";
  } catch (const ad::TfLookupError& e) {
    EXPECT_EQ(e.kind(), TfErrorKind::UnknownFrame);
    EXPECT_NE(std::string(e.what()).find("'nowhere' (target_frame)"), std::string::npos);
  }
}

TEST(TfBuffer, DisconnectedTreesAreReportedWithTheirRoots) {
  ad::TfBuffer b;
  fillRep105(b);
  b.insert(tf("world", "other_robot", 100.0, 0, 0, 0), false);
  const auto r = b.tryLookup("base_link", "other_robot", sec(100.0));
  ASSERT_EQ(r.error_kind, TfErrorKind::NotConnected);
  EXPECT_NE(r.error.find("'base_link' is in the tree rooted at 'map'"), std::string::npos)
      << r.error;
  EXPECT_NE(r.error.find("'other_robot' in the tree rooted at 'world'"), std::string::npos)
      << r.error;
}

TEST(TfBuffer, ExtrapolationSaysWhichWayAndByHowMuch) {
  ad::TfBuffer b;
  fillRep105(b);
  const auto future = b.tryLookup("map", "base_link", sec(105.0));
  ASSERT_EQ(future.error_kind, TfErrorKind::ExtrapolationFuture);
  EXPECT_NEAR(future.extrapolation_s, 3.0, 1e-9);
  EXPECT_NE(future.error.find("into the future by 3.000000000 s"), std::string::npos)
      << future.error;
  EXPECT_NE(future.error.find("'odom' -> 'base_link' (102.000000000 s)"), std::string::npos)
      << future.error;
  const auto past = b.tryLookup("base_link", "map", sec(99.5));
  ASSERT_EQ(past.error_kind, TfErrorKind::ExtrapolationPast);
  EXPECT_NEAR(past.extrapolation_s, 0.5, 1e-9);
  EXPECT_NE(past.error.find("into the past by 0.500000000 s"), std::string::npos) << past.error;
  // One sample only: its exact stamp works, nothing else.
  b.insert(tf("base_link", "arm", 101.0, 0.1, 0, 0), false);
  EXPECT_TRUE(b.tryLookup("base_link", "arm", sec(101.0)).ok());
  EXPECT_EQ(b.tryLookup("base_link", "arm", sec(101.001)).error_kind,
            TfErrorKind::ExtrapolationFuture);
  // A time far beyond any stamp still gives a finite amount and no overflow.
  const auto far = b.tryLookup("map", "base_link", std::numeric_limits<ad::TfTimeNs>::min());
  ASSERT_EQ(far.error_kind, TfErrorKind::ExtrapolationPast);
  EXPECT_GT(far.extrapolation_s, 9e9);
  EXPECT_TRUE(std::isfinite(far.extrapolation_s));
}

TEST(TfBuffer, LeadingSlashIsRefusedInLookupsAndStrippedOnInsertAsTf2Does) {
  ad::TfBuffer b;
  fillRep105(b);
  const auto r = b.tryLookup("/map", "base_link", sec(101.0));
  ASSERT_EQ(r.error_kind, TfErrorKind::InvalidFrameId);
  EXPECT_EQ(r.error,
            "TfBuffer::lookup: target_frame '/map' starts with '/'; tf2 frame ids never do "
            "(use 'map')");
  EXPECT_EQ(b.tryLookup("map", "/base_link", sec(101.0)).error_kind, TfErrorKind::InvalidFrameId);
  EXPECT_EQ(b.tryLookup("map", "", sec(101.0)).error_kind, TfErrorKind::InvalidFrameId);
  // A ROS 1 style publisher: stored under the stripped ids and counted.
  const ad::TfInsertReport report = b.insert(tf("/base_link", "/laser", 0, 0.2, 0, 0), true);
  EXPECT_EQ(report.stored, 1U);
  EXPECT_EQ(report.stripped_slash, 1U);
  EXPECT_NE(report.first_problem.find("stored as 'base_link' -> 'laser'"), std::string::npos)
      << report.first_problem;
  EXPECT_TRUE(b.tryLookup("map", "laser", sec(101.0)).ok());
  EXPECT_FALSE(b.hasFrame("/laser"));
}

TEST(TfBuffer, HistoryIsBoundedInTimeAndInCount) {
  ad::TfBuffer b;  // 10 s
  for (int t = 0; t <= 20; ++t) b.insert(tf("odom", "base_link", t, t, 0, 0), false);
  EXPECT_EQ(b.sampleCount(), 11U);  // 10 s .. 20 s
  EXPECT_TRUE(b.tryLookup("odom", "base_link", sec(10.0)).ok());
  const auto old = b.tryLookup("odom", "base_link", sec(9.5));
  EXPECT_EQ(old.error_kind, TfErrorKind::ExtrapolationPast);
  EXPECT_NEAR(old.extrapolation_s, 0.5, 1e-9);
  // Older than the history: refused, as tf2's TF_OLD_DATA.
  const ad::TfInsertReport late = b.insert(tf("odom", "base_link", 9.0, 0, 0, 0), false);
  EXPECT_EQ(late.rejected_old, 1U);
  EXPECT_NE(late.first_problem.find("beyond the 10 s history"), std::string::npos);
  // A repeated stamp is ignored (TF_REPEATED_DATA): the first value stays.
  EXPECT_EQ(b.insert(tf("odom", "base_link", 15.0, 99, 0, 0), false).rejected_repeated, 1U);
  EXPECT_NEAR(b.lookup("odom", "base_link", sec(15.0)).translation().x(), 15.0, 1e-12);

  // A flood: 1000 samples within one second cannot grow past max_samples_per_edge.
  ad::TfBufferOptions o;
  o.max_samples_per_edge = 50;
  ad::TfBuffer flood(o);
  for (int k = 0; k < 1000; ++k) flood.insert(tf("odom", "base_link", k * 1e-3, k, 0, 0), false);
  EXPECT_EQ(flood.sampleCount(), 50U);
  EXPECT_TRUE(flood.tryLookup("odom", "base_link", sec(0.999)).ok());
  EXPECT_EQ(flood.tryLookup("odom", "base_link", sec(0.949)).error_kind,
            TfErrorKind::ExtrapolationPast);  // the oldest kept is 0.950 s

  // Frames are bounded too.
  ad::TfBufferOptions few;
  few.max_frames = 2;
  ad::TfBuffer small(few);
  small.insert(tf("map", "odom", 0, 0, 0, 0), true);
  small.insert(tf("odom", "base_link", 0, 0, 0, 0), true);
  const ad::TfInsertReport third = small.insert(tf("base_link", "laser", 0, 0, 0, 0), true);
  EXPECT_EQ(third.rejected_frame_limit, 1U);
  EXPECT_EQ(small.frameCount(), 2U);
  EXPECT_FALSE(small.hasFrame("laser"));
}

TEST(TfBuffer, BadTransformsAreCountedNotStored) {
  ad::TfBuffer b;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<ad::TransformStamped> bad{tf("odom", "odom", 1, 0, 0, 0),  // self
                                        tf("", "base_link", 1, 0, 0, 0), tf("odom", "", 1, 0, 0, 0),
                                        tf("odom", "base_link", 1, nan, 0, 0)};
  ad::TransformStamped unnormalised = tf("odom", "base_link", 1, 0, 0, 0);
  unnormalised.rotation = Eigen::Quaterniond(0.5, 0, 0, 0);
  bad.push_back(unnormalised);
  ad::TransformStamped beyond = tf("odom", "base_link", 1, 0, 0, 0);
  beyond.stamp_ns = std::numeric_limits<ad::TfTimeNs>::max();
  bad.push_back(beyond);
  const ad::TfInsertReport r = b.insert(bad, false);
  EXPECT_EQ(r.rejected_invalid, bad.size());
  EXPECT_EQ(r.stored, 0U);
  EXPECT_EQ(r.rejected(), bad.size());
  EXPECT_NE(r.first_problem.find("same frame"), std::string::npos) << r.first_problem;
  EXPECT_EQ(b.frameCount(), 0U);
  // A slightly denormalised quaternion (within tf2's tolerance) is normalised.
  ad::TransformStamped almost = tf("odom", "base_link", 1, 0, 0, 0);
  almost.rotation = Eigen::Quaterniond(1.004, 0, 0, 0);
  EXPECT_EQ(b.insert(almost, false).stored, 1U);
  EXPECT_TRUE(b.lookup("odom", "base_link", sec(1)).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(TfBuffer, ReparentingAndSwitchingKindStartAfresh) {
  ad::TfBuffer b;
  b.insert(tf("odom", "base_link", 1, 1, 0, 0), false);
  b.insert(tf("odom", "base_link", 2, 2, 0, 0), false);
  b.insert(tf("map", "base_link", 3, 5, 0, 0), false);  // now a child of map
  EXPECT_EQ(b.sampleCount(), 1U);
  EXPECT_NEAR(b.lookup("map", "base_link", sec(3)).translation().x(), 5.0, 1e-12);
  EXPECT_FALSE(b.hasFrame("odom"));  // no child names it any more
  EXPECT_EQ(b.tryLookup("odom", "base_link", sec(3)).error_kind, TfErrorKind::UnknownFrame);
  b.insert(tf("map", "base_link", 0, 7, 0, 0), true);  // now static: valid at every time
  EXPECT_NEAR(b.lookup("map", "base_link", sec(1000)).translation().x(), 7.0, 1e-12);
}

TEST(TfBuffer, ALoopInTheTreeIsReportedNotWalkedForever) {
  ad::TfBuffer b;
  b.insert(tf("a", "b", 0, 1, 0, 0), true);
  b.insert(tf("b", "c", 0, 1, 0, 0), true);
  b.insert(tf("c", "a", 0, 1, 0, 0), true);  // a -> b -> c -> a
  b.insert(tf("c", "d", 0, 1, 0, 0), true);
  b.insert(tf("x", "y", 0, 1, 0, 0), true);
  const auto r = b.tryLookup("y", "d", 0);
  ASSERT_EQ(r.error_kind, TfErrorKind::Loop);
  EXPECT_NE(r.error.find("contains a loop"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("c -> a -> b -> c"), std::string::npos) << r.error;
}

TEST(TfBuffer, InsertsAndLookupsFromSeveralThreads) {
  ad::TfBuffer b;
  b.insert(tf("map", "odom", 0, 1, 0, 0), true);
  std::atomic<bool> done{false};
  std::atomic<int> wrong{0};
  std::thread writer([&] {
    for (int k = 0; k < 2000; ++k)
      b.insert(tf("odom", "base_link", k * 0.01, k * 0.01, 0, 0), false);
    done = true;
  });
  std::thread reader([&] {
    while (!done) {
      const auto r = b.tryLookup("map", "base_link", ad::kLatestTime);
      // x(t) = 1 + t whenever a result exists.
      if (r.ok() && std::abs(r.transform.translation().x() - (1.0 + r.stamp_ns * 1e-9)) > 1e-9) {
        ++wrong;
      }
    }
  });
  writer.join();
  reader.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_NEAR(b.lookup("map", "base_link", ad::kLatestTime).translation().x(), 1.0 + 19.99, 1e-9);
}

TEST(TfBuffer, OptionsAreValidated) {
  ad::TfBufferOptions o;
  o.history_s = 0.0;
  EXPECT_THROW(ad::TfBuffer{o}, sngnn2d::ConfigError);
  o = {};
  o.max_samples_per_edge = 1;
  EXPECT_THROW(ad::TfBuffer{o}, sngnn2d::ConfigError);
  o = {};
  o.max_frames = 0;
  try {
    ad::TfBuffer bad(o);
    FAIL();
  } catch (const sngnn2d::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "TfBufferOptions::validate: max_frames = 0 must be in [1, 100000]");
  }
}

TEST(TfBuffer, PlanarPoseAndTimeHelpers) {
  const sngnn2d::Pose2D p = ad::planarPose(ad::makeIsometry({3, -4, 1}, yawQ(2.5)));
  EXPECT_DOUBLE_EQ(p.x, 3.0);
  EXPECT_DOUBLE_EQ(p.y, -4.0);
  EXPECT_NEAR(p.yaw, 2.5, 1e-12);
  EXPECT_NEAR(yawOf(ad::makeIsometry({0, 0, 0}, yawQ(-3.0))), -3.0, 1e-12);
  EXPECT_EQ(ad::tfTime(12, 500'000'000U), 12'500'000'000LL);
  EXPECT_EQ(ad::tfTimeFromSeconds(12.5), 12'500'000'000LL);
  EXPECT_EQ(ad::toString(TfErrorKind::ExtrapolationPast), "extrapolation into the past");
}
