// Tests of the dynamic teacher (training/teacher.hpp): the motion rules, the wall rule, the
// combination formula, and its labels with the shipped SNGNN-1D (models/sngnn1d.model).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/generator.hpp"
#include "sngnn2d/training/teacher.hpp"

namespace sngnn2d::training {
namespace {

constexpr double kPi = std::numbers::pi;

const Model& shipped1d() {
  static const Model model =
      loadModel(std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn1d.model");
  return model;
}

/// A square room of half-side `half` around the robot.
std::vector<Point2> squareRoom(double half) {
  return {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
}

Human human(EntityId id, double x, double y, double yaw, double vx = 0.0, double vy = 0.0) {
  Human h;
  h.id = id;
  h.x = x;
  h.y = y;
  h.yaw = yaw;
  h.vx = vx;
  h.vy = vy;
  return h;
}

/// Mean disruption (1 - acceptability) of a map over the cells whose centres lie in the box.
double meanDisruption(const MapF& map, double x_lo, double x_hi, double y_lo, double y_hi) {
  double sum = 0.0;
  int n = 0;
  for (int r = 0; r < kMapSize; ++r) {
    for (int c = 0; c < kMapSize; ++c) {
      const Point2 p = cellCentre({r, c});
      if (p.x() >= x_lo && p.x() <= x_hi && p.y() >= y_lo && p.y() <= y_hi) {
        sum += 1.0 - map(r, c);
        ++n;
      }
    }
  }
  EXPECT_GT(n, 0);
  return n > 0 ? sum / n : 0.0;
}

// ---- Options ------------------------------------------------------------------------------------

TEST(TeacherOptions, DefaultsAreThoseOfTheIssueAndValid) {
  const TeacherOptions o;
  EXPECT_EQ(o.times_s, (std::vector<double>{0.0, 0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(o.tau_s, 1.5);
  EXPECT_EQ(o.heading_min_speed_mps, 0.1);
  EXPECT_NO_THROW(o.validate());
}

TEST(TeacherOptions, RejectsUnusableSettings) {
  const auto rejected = [](auto change) {
    TeacherOptions o;
    change(o);
    EXPECT_THROW(o.validate(), ConfigError);
  };
  rejected([](TeacherOptions& o) { o.times_s.clear(); });
  rejected([](TeacherOptions& o) { o.times_s = {0.5, 1.0}; });       // the present is missing
  rejected([](TeacherOptions& o) { o.times_s = {0.0, 1.0, 1.0}; });  // not strictly increasing
  rejected([](TeacherOptions& o) { o.times_s = {0.0, 2.0, 1.0}; });
  rejected([](TeacherOptions& o) { o.times_s = {0.0, std::nan("")}; });
  rejected([](TeacherOptions& o) { o.times_s.assign(65, 0.0); });
  rejected([](TeacherOptions& o) { o.tau_s = 0.0; });
  rejected([](TeacherOptions& o) { o.tau_s = std::nan(""); });
  rejected([](TeacherOptions& o) { o.heading_min_speed_mps = -0.1; });
  rejected([](TeacherOptions& o) { o.wall_margin_m = -1.0; });
  try {
    TeacherOptions o;
    o.tau_s = -2.0;
    o.validate();
    ADD_FAILURE() << "tau_s = -2 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tau_s = -2"), std::string::npos) << e.what();
  }
}

// ---- Motion rules -------------------------------------------------------------------------------

TEST(TeacherMotion, AGroupMovesWithItsMeanVelocityAndObjectsHoldPeople) {
  Scene s;
  s.humans = {human(1, 1.0, 0.0, 0.0, 1.0, 0.0),     // 1-2-3 one group (a chain of links)
              human(2, 2.0, 0.0, kPi, 0.0, 1.0),     //
              human(3, 2.0, 1.0, 0.0, 0.5, -0.4),    //
              human(4, -1.0, 1.0, 0.0, 0.3, 0.7),    // alone
              human(5, -2.0, -1.0, 0.0, 1.0, 0.0),   // 5-6 a pair, 6 looks at object 9
              human(6, -2.0, -2.0, 0.0, -1.0, 0.0),  //
              human(7, 0.0, -2.0, 0.0, 0.8, 0.1)};   // alone, at an object
  s.objects = {{9, -3.0, -2.0, 0.0}, {10, 0.0, -3.0, 0.0}};
  s.interactions = {{1, 2}, {2, 1}, {3, 2}, {5, 6}, {6, 5}, {6, 9}, {7, 10}};
  const std::vector<Point2> v = predictedVelocities(s);
  ASSERT_EQ(v.size(), 7u);
  const Point2 mean = (Point2(1.0, 0.0) + Point2(0.0, 1.0) + Point2(0.5, -0.4)) / 3.0;
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(v[i].isApprox(mean, 1e-12)) << i << ": " << v[i].transpose();
  EXPECT_EQ(v[3], Point2(0.3, 0.7));
  EXPECT_EQ(v[4], Point2::Zero());
  EXPECT_EQ(v[5], Point2::Zero());
  EXPECT_EQ(v[6], Point2::Zero());

  // In the predicted scene the group keeps its shape and faces where it goes.
  s.room = squareRoom(20.0);
  const Scene later = predictScene(s, 1.5);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(later.humans[i].x, s.humans[i].x + 1.5 * mean.x(), 1e-12);
    EXPECT_NEAR(later.humans[i].y, s.humans[i].y + 1.5 * mean.y(), 1e-12);
    EXPECT_NEAR(later.humans[i].yaw, std::atan2(mean.y(), mean.x()), 1e-12);
  }
  const Point2 d0(s.humans[0].x - s.humans[2].x, s.humans[0].y - s.humans[2].y);
  const Point2 d1(later.humans[0].x - later.humans[2].x, later.humans[0].y - later.humans[2].y);
  EXPECT_NEAR((d1 - d0).norm(), 0.0, 1e-12);
  for (int i = 4; i < 7; ++i) {  // held by objects: exactly where they were, heading kept
    EXPECT_EQ(later.humans[i].x, s.humans[i].x);
    EXPECT_EQ(later.humans[i].y, s.humans[i].y);
    EXPECT_EQ(later.humans[i].yaw, s.humans[i].yaw);
  }
}

TEST(TeacherMotion, HeadingFollowsTheVelocityAboveTheThresholdOnlyAfterTimeZero) {
  Scene s;
  s.room = squareRoom(10.0);
  s.humans = {human(1, 1.0, 0.0, 0.3, 0.0, 1.0), human(2, -1.0, 0.0, 0.3, 0.05, 0.05)};
  const Scene now = predictScene(s, 0.0);
  EXPECT_EQ(now.humans[0].yaw, 0.3);
  EXPECT_EQ(now.humans[0].x, 1.0);
  EXPECT_EQ(now.humans[0].y, 0.0);
  const Scene later = predictScene(s, 1.0);
  EXPECT_NEAR(later.humans[0].yaw, kPi / 2, 1e-12);
  EXPECT_EQ(later.humans[1].yaw, 0.3) << "0.07 m/s is below heading_min_speed_mps";
  EXPECT_NEAR(later.humans[1].x, -0.95, 1e-12);  // it still moves
  EXPECT_THROW(predictScene(s, -1.0), ConfigError);
}

// ---- The wall rule ------------------------------------------------------------------------------

TEST(TeacherWalls, AWalkerStopsAtTheWallWithTheMarginAndStaysInside) {
  Scene s;
  s.room = squareRoom(3.0);
  s.humans = {human(1, 2.0, 0.0, 0.0, 1.0, 0.0)};
  const TeacherOptions o;  // margin 0.2 m: stops at x = 2.8, reached at t = 0.8 s
  EXPECT_NEAR(predictScene(s, 0.5, o).humans[0].x, 2.5, 1e-12);
  for (double t : {1.0, 1.5, 2.0, 10.0}) {
    const Human h = predictScene(s, t, o).humans[0];
    EXPECT_NEAR(h.x, 3.0 - o.wall_margin_m, 1e-9) << "t = " << t;
    EXPECT_EQ(h.y, 0.0);
    EXPECT_EQ(h.vx, 0.0) << "a stopped walker has no velocity";
    EXPECT_NEAR(h.yaw, 0.0, 1e-12);
  }
  // Diagonally towards a corner: at least the margin from both walls it approaches.
  s.humans = {human(1, 1.0, 1.5, 0.0, 1.3, 0.6)};
  for (double t : {0.5, 1.0, 1.5, 2.0}) {
    const Human h = predictScene(s, t, o).humans[0];
    EXPECT_LE(h.x, 3.0 - o.wall_margin_m + 1e-9) << "t = " << t;
    EXPECT_LE(h.y, 3.0 - o.wall_margin_m + 1e-9) << "t = " << t;
  }
  EXPECT_NEAR(predictScene(s, 2.0, o).humans[0].x, 2.8, 1e-9);  // x reaches the margin first
  // Within the margin already: it may walk away from the wall, not towards it.
  s.humans = {human(1, 2.9, 0.0, 0.0, -1.0, 0.0), human(2, -2.9, 1.0, 0.0, -1.0, 0.0)};
  const Scene later = predictScene(s, 1.0, o);
  EXPECT_NEAR(later.humans[0].x, 1.9, 1e-12);
  EXPECT_EQ(later.humans[1].x, -2.9);
}

TEST(TeacherWalls, AGroupStopsTogetherWhenItsFirstMemberReachesAWall) {
  Scene s;
  s.room = squareRoom(3.0);
  s.humans = {human(1, 2.0, 0.0, 0.0, 1.0, 0.0), human(2, 0.5, 0.0, kPi, 1.0, 0.0)};
  s.interactions = {{1, 2}, {2, 1}};
  const Scene later = predictScene(s, 2.0);
  EXPECT_NEAR(later.humans[0].x, 2.8, 1e-9);
  EXPECT_NEAR(later.humans[1].x, 1.3, 1e-9) << "the partner stops when the first one does";
}

TEST(TeacherWalls, WithoutARoomNobodyStops) {
  Scene s;
  s.humans = {human(1, 2.0, 0.0, 0.0, 1.0, 0.0)};
  EXPECT_NEAR(predictScene(s, 2.0).humans[0].x, 4.0, 1e-12);
}

TEST(TeacherMotion, PredictionCommutesWithTheMirror) {
  const Scene s = [] {
    GeneratorOptions g;
    g.motion.enabled = true;
    g.motion.standing_fraction = 0.0;
    for (std::uint64_t k = 0;; ++k) {  // a scene with a few walkers
      Scene c = generateScene(11, k, g);
      if (c.humans.size() >= 3) return c;
    }
  }();
  for (double t : {0.5, 2.0}) {
    const Scene a = mirrorLeftRight(predictScene(s, t));
    const Scene b = predictScene(mirrorLeftRight(s), t);
    ASSERT_EQ(a.humans.size(), b.humans.size());
    for (std::size_t i = 0; i < a.humans.size(); ++i) {
      EXPECT_NEAR(a.humans[i].x, b.humans[i].x, 1e-9) << i;
      EXPECT_NEAR(a.humans[i].y, b.humans[i].y, 1e-9) << i;
      EXPECT_NEAR(std::remainder(a.humans[i].yaw - b.humans[i].yaw, 2 * kPi), 0.0, 1e-9) << i;
      EXPECT_NEAR(a.humans[i].vy, b.humans[i].vy, 1e-9) << i;
    }
  }
}

// ---- The combination ----------------------------------------------------------------------------

TEST(TeacherCombination, IsOneMinusTheLargestDiscountedDisruption) {
  TeacherOptions o;
  o.times_s = {0.0, 1.0, 2.0};
  o.tau_s = 1.5;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<MapF> maps(3, MapF(kMapSize, kMapSize));
  for (MapF& m : maps) {
    for (int c = 0; c < kMapCells; ++c) m.data()[c] = u(rng);
  }
  MapF out;
  combinePredictedMaps(maps, o, out);
  ASSERT_EQ(out.rows(), kMapSize);
  for (int c = 0; c < kMapCells; c += 7) {
    double disruption = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      disruption =
          std::max(disruption, std::exp(-o.times_s[k] / o.tau_s) * (1.0 - maps[k].data()[c]));
    }
    EXPECT_NEAR(out.data()[c], 1.0 - disruption, 1e-6) << "cell " << c;
  }
  // The same map at every time is returned bit for bit.
  std::vector<MapF> same(3, maps[1]);
  combinePredictedMaps(same, o, out);
  EXPECT_TRUE(out == maps[1]);
  EXPECT_THROW(combinePredictedMaps(std::span<const MapF>(maps.data(), 2), o, out), ConfigError);
}

// ---- Labels from the shipped SNGNN-1D -----------------------------------------------------------

TEST(DynamicTeacher, AtZeroVelocityTheLabelIsBitForBitTheStaticOne) {
  DynamicTeacher teacher(shipped1d());
  MapSampler sampler(shipped1d());
  GeneratorOptions g;
  g.reject_plain_rectangles = true;
  g.subtract_probability = 0.1;
  int with_humans = 0;
  for (std::uint64_t k = 0; k < 6; ++k) {
    const Scene s = generateScene(2025, k, g);  // static: every velocity is 0
    with_humans += !s.humans.empty();
    const std::size_t before = teacher.samplesTaken();
    EXPECT_TRUE(teacher.label(s) == sampler.sample(s)) << s.identifier;
    EXPECT_EQ(teacher.samplesTaken() - before, 1u) << "standing people: S_t = S_0 for every t";
  }
  EXPECT_GE(with_humans, 3);
  // Velocities that the motion rules cancel (people held by an object) give the static label too.
  Scene s;
  s.room = squareRoom(4.0);
  s.humans = {human(1, 1.5, 1.0, -kPi / 2, 0.0, -1.0)};
  s.objects = {{2, 1.5, 0.2, kPi / 2}};
  s.interactions = {{1, 2}};
  EXPECT_TRUE(teacher.label(s) == sampler.sample(s));
}

TEST(DynamicTeacher, AWalkerRaisesTheCostAheadOfItAndNotBehind) {
  // A person 1.5 m ahead of the robot walking towards the robot's left (+y) at 1.2 m/s, and a
  // standing copy. Ahead of it (+y side) the walker's future positions make the label less
  // acceptable; behind it (-y side) it walks away, and the present (t = 0) dominates.
  Scene standing;
  standing.room = squareRoom(5.0);
  standing.humans = {human(1, 1.5, 0.0, kPi / 2)};
  Scene walking = standing;
  walking.humans[0].vy = 1.2;
  DynamicTeacher teacher(shipped1d());
  const MapF a_walk = teacher.label(walking);
  const MapF a_stand = teacher.label(standing);
  EXPECT_EQ(teacher.samplesTaken(), 6u);  // 5 for the walker, 1 for the standing copy
  const double ahead_walk = meanDisruption(a_walk, 1.0, 2.0, 1.0, 2.5);
  const double ahead_stand = meanDisruption(a_stand, 1.0, 2.0, 1.0, 2.5);
  const double behind_walk = meanDisruption(a_walk, 1.0, 2.0, -2.5, -1.0);
  const double behind_stand = meanDisruption(a_stand, 1.0, 2.0, -2.5, -1.0);
  std::cout << "[ teacher ] disruption ahead " << ahead_stand << " -> " << ahead_walk << ", behind "
            << behind_stand << " -> " << behind_walk << "\n";
  EXPECT_GT(ahead_walk - ahead_stand, 0.05);
  EXPECT_LT(std::abs(behind_walk - behind_stand), 0.01);
  EXPECT_GT(ahead_walk - ahead_stand, 5.0 * std::abs(behind_walk - behind_stand));
  // The label never makes a place more acceptable than the present scene does.
  for (int c = 0; c < kMapCells; ++c) ASSERT_LE(a_walk.data()[c], a_stand.data()[c]) << c;
}

TEST(DynamicTeacher, AWalkerStoppedByAWallIsSampledOncePerPlace) {
  Scene s;
  s.room = squareRoom(3.0);
  s.humans = {human(1, 2.0, 1.0, 0.0, 1.0, 0.0)};  // reaches x = 2.8 at t = 0.8 s
  DynamicTeacher teacher(shipped1d());
  teacher.label(s);
  EXPECT_EQ(teacher.samplesTaken(), 3u) << "t = 0, 0.5, then 1, 1.5 and 2 at the same place";
}

TEST(DynamicTeacher, RejectsAnInvalidSceneAnd2DModel) {
  DynamicTeacher teacher(shipped1d());
  Scene bad;
  bad.humans = {human(1, 0.0, 0.0, 0.0, 30.0, 0.0)};  // 30 m/s is above max_speed_mps
  EXPECT_THROW(teacher.label(bad), InvalidSceneError);
  TeacherOptions o;
  o.tau_s = 0.0;
  EXPECT_THROW(DynamicTeacher(shipped1d(), o), ConfigError);
  EXPECT_THROW(DynamicTeacher(initRandomModel({}, 1)), ConfigError);
}

}  // namespace
}  // namespace sngnn2d::training
