// Tests of the SocNav1-style scenario generator (training/generator.hpp), with the scene files
// `sngnn2d generate` writes (writeSceneFile).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/generator.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::training {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;

constexpr double kPi = std::numbers::pi;
constexpr std::uint64_t kSeed = 20240611;
constexpr std::size_t kStatScenes = 2000;

double angleDiff(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * kPi));
}

/// Field-by-field comparison; tol = 0 asks for bit-identical numbers.
::testing::AssertionResult sameScene(const Scene& a, const Scene& b, double tol) {
  auto close = [tol](double x, double y) { return tol == 0.0 ? x == y : std::abs(x - y) <= tol; };
  auto closeAngle = [tol](double x, double y) {
    return tol == 0.0 ? x == y : angleDiff(x, y) <= tol;
  };
  if (a.identifier != b.identifier) {
    return ::testing::AssertionFailure() << "identifier " << a.identifier << " vs " << b.identifier;
  }
  if (a.score != b.score) return ::testing::AssertionFailure() << "score differs";
  if (a.humans.size() != b.humans.size()) {
    return ::testing::AssertionFailure()
           << "humans " << a.humans.size() << " vs " << b.humans.size();
  }
  for (std::size_t i = 0; i < a.humans.size(); ++i) {
    const Human& p = a.humans[i];
    const Human& q = b.humans[i];
    if (p.id != q.id || !close(p.x, q.x) || !close(p.y, q.y) || !closeAngle(p.yaw, q.yaw) ||
        !close(p.vx, q.vx) || !close(p.vy, q.vy)) {
      return ::testing::AssertionFailure()
             << "humans[" << i << "] (" << p.id << ", " << p.x << ", " << p.y << ", " << p.yaw
             << ") vs (" << q.id << ", " << q.x << ", " << q.y << ", " << q.yaw << ")";
    }
  }
  if (a.objects.size() != b.objects.size()) {
    return ::testing::AssertionFailure()
           << "objects " << a.objects.size() << " vs " << b.objects.size();
  }
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const Object& p = a.objects[i];
    const Object& q = b.objects[i];
    if (p.id != q.id || !close(p.x, q.x) || !close(p.y, q.y) || !closeAngle(p.yaw, q.yaw)) {
      return ::testing::AssertionFailure() << "objects[" << i << "] differs";
    }
  }
  if (a.room.size() != b.room.size()) {
    return ::testing::AssertionFailure() << "room " << a.room.size() << " vs " << b.room.size();
  }
  for (std::size_t i = 0; i < a.room.size(); ++i) {
    if (!close(a.room[i].x(), b.room[i].x()) || !close(a.room[i].y(), b.room[i].y())) {
      return ::testing::AssertionFailure() << "room[" << i << "] (" << a.room[i].transpose()
                                           << ") vs (" << b.room[i].transpose() << ")";
    }
  }
  if (a.interactions.size() != b.interactions.size()) {
    return ::testing::AssertionFailure()
           << "interactions " << a.interactions.size() << " vs " << b.interactions.size();
  }
  for (std::size_t i = 0; i < a.interactions.size(); ++i) {
    if (a.interactions[i].a != b.interactions[i].a || a.interactions[i].b != b.interactions[i].b) {
      return ::testing::AssertionFailure() << "interactions[" << i << "] differs";
    }
  }
  return ::testing::AssertionSuccess();
}

BPolygon toBoost(const std::vector<Point2>& ring) {
  BPolygon poly;
  for (const Point2& p : ring) poly.outer().emplace_back(p.x(), p.y());
  if (!ring.empty()) poly.outer().emplace_back(ring.front().x(), ring.front().y());
  bg::correct(poly);
  return poly;
}

BPolygon square(double cx, double cy, double half) {
  return toBoost({{cx - half, cy - half},
                  {cx + half, cy - half},
                  {cx + half, cy + half},
                  {cx - half, cy + half}});
}

// ---- The expected human-count distribution, computed analytically --------------------------

double normalCdf(double x) {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

/// P(int(|N(mean, sd)|) mod 15 = j), then 0 -> uniform {0, 1, 2} when `zero_rule`.
std::array<double, 15> expectedCountDistribution(double mean, double sd, bool zero_rule) {
  std::array<double, 15> q{};
  for (int m = 0; m < 15 * 40; ++m) {  // |X| < 600 covers everything for sd <= 10
    const double pos = normalCdf((m + 1 - mean) / sd) - normalCdf((m - mean) / sd);
    const double neg = normalCdf((-m - mean) / sd) - normalCdf((-m - 1 - mean) / sd);
    q[static_cast<std::size_t>(m % 15)] += pos + neg;
  }
  if (!zero_rule) return q;
  std::array<double, 15> p = q;
  p[0] = q[0] / 3.0;
  p[1] += q[0] / 3.0;
  p[2] += q[0] / 3.0;
  return p;
}

/// Bins whose count lies more than 4 binomial standard errors from n * p (plus half a count for
/// the discreteness of tiny bins).
std::vector<int> binsOff(const std::array<int, 15>& counts, const std::array<double, 15>& p,
                         int n) {
  std::vector<int> off;
  for (std::size_t j = 0; j < 15; ++j) {
    const double expected = n * p[j];
    const double sigma = std::sqrt(n * p[j] * (1.0 - p[j]));
    if (std::abs(counts[j] - expected) > 4.0 * sigma + 0.5) off.push_back(static_cast<int>(j));
  }
  return off;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// ---- 2000 scenes shared by the statistics tests ---------------------------------------------

class GeneratorStats : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto start = std::chrono::steady_clock::now();
    scenes_ = new std::vector<GeneratedScene>();
    for (std::size_t k = 0; k < kStatScenes; ++k)
      scenes_->push_back(generateSceneWithInfo(kSeed, k));
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "[ generator ] " << kStatScenes << " scenes in " << s
              << " s: " << static_cast<double>(kStatScenes) / s << " scenes/s\n";
  }
  static void TearDownTestSuite() {
    delete scenes_;
    scenes_ = nullptr;
  }
  static const std::vector<GeneratedScene>& scenes() { return *scenes_; }

 private:
  static std::vector<GeneratedScene>* scenes_;
};
std::vector<GeneratedScene>* GeneratorStats::scenes_ = nullptr;

// ---- Reproducibility ----------------------------------------------------------------------

TEST(Generator, SameSeedAndIndexGiveTheSameScene) {
  for (std::uint64_t k : {0u, 1u, 17u, 999u}) {
    EXPECT_TRUE(sameScene(generateScene(kSeed, k), generateScene(kSeed, k), 0.0)) << "index " << k;
  }
}

TEST(Generator, DifferentIndexOrSeedGivesADifferentScene) {
  const Scene a = generateScene(kSeed, 5);
  EXPECT_FALSE(sameScene(a, generateScene(kSeed, 6), 0.0));
  Scene other_seed = generateScene(kSeed + 1, 5);
  other_seed.identifier = a.identifier;  // compare the content, not the name
  EXPECT_FALSE(sameScene(a, other_seed, 0.0));
  // No two rooms among the first 200 scenes coincide.
  std::set<std::pair<double, double>> first_points;
  for (std::uint64_t k = 0; k < 200; ++k) {
    const Scene s = generateScene(kSeed, k);
    first_points.insert({s.room.front().x(), s.room.front().y()});
  }
  EXPECT_EQ(first_points.size(), 200u);
}

TEST(Generator, SceneKIsTheSameInABatchFromZeroOrFromK) {
  constexpr std::uint64_t k = 37;
  const std::vector<Scene> from_zero = generateScenes(kSeed, 0, k + 3);
  const std::vector<Scene> from_k = generateScenes(kSeed, k, 1);
  ASSERT_EQ(from_zero.size(), k + 3);
  ASSERT_EQ(from_k.size(), 1u);
  EXPECT_TRUE(sameScene(from_zero[k], from_k[0], 0.0));
  EXPECT_TRUE(sameScene(from_zero[k], generateScene(kSeed, k), 0.0));
  EXPECT_EQ(from_k[0].identifier, "gen-" + std::to_string(kSeed) + "-37");
  EXPECT_FALSE(from_k[0].score.has_value());
}

TEST(Generator, SceneSeedMixesSeedAndIndex) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t s = 0; s < 20; ++s) {
    for (std::uint64_t k = 0; k < 50; ++k) seeds.insert(sceneSeed(s, k));
  }
  EXPECT_EQ(seeds.size(), 20u * 50u);
}

// A fingerprint of every number of 200 scenes (bit patterns, ids, counts), pinned to the value
// the generator gave before it moved onto base's Rng and wrapAngle: the scenes of a seed are a
// contract (bootstrapped sets, published figures), so any change to the streams shows here.
std::uint64_t fingerprint(std::uint64_t seed, std::uint64_t first, std::uint64_t count,
                          const GeneratorOptions& options) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a over little-endian bytes
  const auto mix = [&](std::uint64_t v) {
    for (int k = 0; k < 8; ++k) {
      h ^= (v >> (8 * k)) & 0xff;
      h *= 0x100000001b3ULL;
    }
  };
  const auto mixd = [&](double d) { mix(std::bit_cast<std::uint64_t>(d)); };
  for (std::uint64_t i = first; i < first + count; ++i) {
    const Scene s = generateScene(seed, i, options);
    mix(s.humans.size());
    for (const Human& p : s.humans) {
      mix(p.id);
      mixd(p.x);
      mixd(p.y);
      mixd(p.yaw);
    }
    mix(s.objects.size());
    for (const Object& p : s.objects) {
      mix(p.id);
      mixd(p.x);
      mixd(p.y);
      mixd(p.yaw);
    }
    mix(s.room.size());
    for (const Point2& p : s.room) {
      mixd(p.x());
      mixd(p.y());
    }
    mix(s.interactions.size());
    for (const Interaction& it : s.interactions) {
      mix(it.a);
      mix(it.b);
    }
  }
  return h;
}

TEST(Generator, ScenesAreBitForBitThoseOfEarlierVersions) {
  EXPECT_EQ(fingerprint(7, 0, 200, {}), 0x94d2968744cf769fULL);
  GeneratorOptions socnav1_rooms;  // `sngnn2d generate --room-style socnav1`
  socnav1_rooms.reject_plain_rectangles = true;
  socnav1_rooms.subtract_probability = 0.1;
  EXPECT_EQ(fingerprint(2024, 1000, 200, socnav1_rooms), 0xd18409d24c9d38e7ULL);
}

TEST(Generator, RejectsUnusableOptions) {
  GeneratorOptions bad;
  bad.partner_probability = 1.5;
  EXPECT_THROW(generateScene(1, 0, bad), ConfigError);
  bad = {};
  bad.partner_min_m = 2.0;
  bad.partner_max_m = 1.0;
  EXPECT_THROW(validateGeneratorOptions(bad), ConfigError);
  bad = {};
  bad.max_human_attempts = 0;
  EXPECT_THROW(validateGeneratorOptions(bad), ConfigError);
  bad = {};
  bad.human_width_m = std::nan("");
  EXPECT_THROW(validateGeneratorOptions(bad), ConfigError);
  EXPECT_NO_THROW(validateGeneratorOptions(GeneratorOptions{}));
}

TEST(Generator, OptionsChangeTheScenes) {
  GeneratorOptions no_companions;
  no_companions.partner_probability = 0.0;
  no_companions.object_probability = 0.0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const Scene s = generateScene(kSeed, k, no_companions);
    EXPECT_TRUE(s.interactions.empty());
    EXPECT_TRUE(s.objects.empty());
  }
  GeneratorOptions all_partners;
  all_partners.partner_probability = 1.0;
  int humans = 0, links = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const Scene s = generateScene(kSeed, k, all_partners);
    humans += static_cast<int>(s.humans.size());
    links += static_cast<int>(s.interactions.size());
    EXPECT_TRUE(s.objects.empty());
  }
  EXPECT_GT(links, humans * 3 / 4);  // 2 directed links per pair of humans, most partners fit
}

// ---- Statistics of 2000 scenes --------------------------------------------------------------

TEST_F(GeneratorStats, EverySceneValidatesAndHasConsistentIds) {
  for (const GeneratedScene& g : scenes()) {
    const Scene& s = g.scene;
    const auto problem = checkScene(s);
    ASSERT_FALSE(problem.has_value()) << s.identifier << ": " << *problem;
    std::vector<EntityId> ids;
    for (const Human& h : s.humans) ids.push_back(h.id);
    for (const Object& o : s.objects) ids.push_back(o.id);
    std::sort(ids.begin(), ids.end());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      ASSERT_EQ(ids[i], static_cast<EntityId>(i + 1)) << s.identifier << ": ids are 1..n";
    }
    ASSERT_EQ(static_cast<int>(s.humans.size()), g.info.primary_humans + g.info.partners_placed);
    ASSERT_EQ(static_cast<int>(s.objects.size()), g.info.objects_placed);
    ASSERT_EQ(static_cast<int>(s.interactions.size()),
              2 * g.info.partners_placed + g.info.objects_placed);
  }
}

TEST_F(GeneratorStats, HumanCountFollowsTheSocNav1Distribution) {
  std::array<int, 15> counts{};
  int dropped = 0;
  for (const GeneratedScene& g : scenes()) {
    ASSERT_GE(g.info.drawn_humans, 0);
    ASSERT_LT(g.info.drawn_humans, 15);
    ++counts[static_cast<std::size_t>(g.info.drawn_humans)];
    dropped += g.info.drawn_humans - g.info.primary_humans;
  }
  const int n = static_cast<int>(scenes().size());
  const auto expected = expectedCountDistribution(1.0, 4.0, true);
  double total = 0.0;
  for (double p : expected) total += p;
  EXPECT_NEAR(total, 1.0, 1e-12);
  std::string table;
  for (std::size_t j = 0; j < 15; ++j) {
    table += std::to_string(j) + ": " + std::to_string(counts[j]) + " vs " +
             std::to_string(n * expected[j]) + "\n";
  }
  EXPECT_TRUE(binsOff(counts, expected, n).empty()) << table;
  // The check has the power to tell close alternatives apart: without the 0 -> {0, 1, 2} rule, or
  // with sd 3 instead of 4, some bins fall outside 4 sigma.
  EXPECT_FALSE(binsOff(counts, expectedCountDistribution(1.0, 4.0, false), n).empty());
  EXPECT_FALSE(binsOff(counts, expectedCountDistribution(1.0, 3.0, true), n).empty());
  // Humans are dropped only when a room cannot hold them after max_layout_attempts layouts.
  EXPECT_LE(dropped, n / 200) << "humans dropped";
}

TEST_F(GeneratorStats, InteractionRatesMatchTheStrategy) {
  int primaries = 0, partner_req = 0, partner_ok = 0, object_req = 0, object_ok = 0;
  for (const GeneratedScene& g : scenes()) {
    primaries += g.info.primary_humans;
    partner_req += g.info.partners_requested;
    partner_ok += g.info.partners_placed;
    object_req += g.info.objects_requested;
    object_ok += g.info.objects_placed;
  }
  ASSERT_GT(primaries, 4000);
  // Draws: 1/3 partner, (2/3)(1/2) = 1/3 object, each within 4 binomial sigma.
  const double sigma = std::sqrt(primaries * (1.0 / 3.0) * (2.0 / 3.0));
  EXPECT_NEAR(partner_req, primaries / 3.0, 4.0 * sigma);
  EXPECT_NEAR(object_req, primaries / 3.0, 4.0 * sigma);
  // Placement: most fit (measured 94% of partners and 95% of objects with seed kSeed).
  EXPECT_GE(partner_ok, 0.90 * partner_req);
  EXPECT_GE(object_ok, 0.90 * object_req);
  // Interactions (pairs) per primary human: 2/3 at most, at least 0.9 * 2/3 after rejections.
  const double rate = static_cast<double>(partner_ok + object_ok) / primaries;
  std::cout << "[ generator ] interactions per primary human " << rate << " (partners "
            << partner_ok << "/" << partner_req << ", objects " << object_ok << "/" << object_req
            << ", primaries " << primaries << ")\n";
  EXPECT_GE(rate, 0.60);
  EXPECT_LE(rate, 2.0 / 3.0 + 4.0 * std::sqrt(2.0 / 9.0 / primaries));
}

TEST_F(GeneratorStats, RoomsArePlausibleAndHoldTheRobot) {
  std::vector<double> areas;
  int subtracted = 0, united = 0;
  const BPolygon robot = square(0.0, 0.0, 0.25);
  for (const GeneratedScene& g : scenes()) {
    const BPolygon room = toBoost(g.scene.room);
    ASSERT_TRUE(bg::is_valid(room)) << g.scene.identifier;
    ASSERT_TRUE(bg::within(robot, room)) << g.scene.identifier << ": robot outside its room";
    const double area = bg::area(room);
    EXPECT_NEAR(area, g.info.room_area_m2, 1e-9);
    EXPECT_GE(area, GeneratorOptions{}.min_room_area_m2);
    areas.push_back(area);
    subtracted += g.info.room_subtracted;
    united += g.info.room_united;
  }
  const double med = median(areas);
  std::sort(areas.begin(), areas.end());
  std::cout << "[ generator ] room area m^2: 5% " << areas[areas.size() / 20] << ", median " << med
            << ", 95% " << areas[areas.size() * 19 / 20] << "\n";
  // One rectangle alone is about 3.8 m x 7.3 m on average (28 m^2); SocNav1's median is 39 m^2.
  EXPECT_GE(med, 15.0);
  EXPECT_LE(med, 60.0);
  // Each operation is drawn with probability 1/2; degenerate results are redrawn, which favours
  // rooms without a difference a little, so only a loose band.
  const int n = static_cast<int>(scenes().size());
  EXPECT_GT(subtracted, n / 4);
  EXPECT_LT(subtracted, 3 * n / 4);
  EXPECT_GT(united, n / 4);
  EXPECT_LT(united, 3 * n / 4);
}

TEST_F(GeneratorStats, EntitiesFitAndKeepTheirDistances) {
  const GeneratorOptions opt;
  for (const GeneratedScene& g : scenes()) {
    const Scene& s = g.scene;
    const BPolygon room = toBoost(s.room);
    std::vector<Point2> centres;
    for (const Human& h : s.humans) centres.emplace_back(h.x, h.y);
    for (const Object& o : s.objects) centres.emplace_back(o.x, o.y);
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const Point2& c = centres[i];
      ASSERT_TRUE(bg::within(BPoint(c.x(), c.y()), room)) << s.identifier;
      const double dx = std::max(0.0, std::abs(c.x()) - opt.robot_half_size_m);
      const double dy = std::max(0.0, std::abs(c.y()) - opt.robot_half_size_m);
      ASSERT_GE(std::hypot(dx, dy), opt.min_robot_clearance_m - 1e-9) << s.identifier;
      for (std::size_t j = i + 1; j < centres.size(); ++j) {
        ASSERT_GE((c - centres[j]).norm(), opt.min_entity_spacing_m - 1e-9) << s.identifier;
      }
    }
  }
}

TEST_F(GeneratorStats, EveryPartnerLiesAheadOfItsHumanAndFacesIt) {
  int human_links = 0, object_links = 0;
  for (const GeneratedScene& g : scenes()) {
    const Scene& s = g.scene;
    std::map<EntityId, const Human*> humans;
    std::map<EntityId, const Object*> objects;
    for (const Human& h : s.humans) humans[h.id] = &h;
    for (const Object& o : s.objects) objects[o.id] = &o;
    std::set<std::pair<EntityId, EntityId>> listed;
    for (const Interaction& it : s.interactions) {
      ASSERT_TRUE(listed.insert({it.a, it.b}).second) << s.identifier << ": duplicate link";
      ASSERT_TRUE(humans.count(it.a)) << s.identifier << ": a link starts at a human";
      const Human& h = *humans[it.a];
      const Point2 from(h.x, h.y);
      Point2 to;
      double to_yaw = 0.0, lo = 0.0, hi = 0.0;
      if (humans.count(it.b)) {
        const Human& p = *humans[it.b];
        to = {p.x, p.y};
        to_yaw = p.yaw;
        lo = 0.5;
        hi = 3.5;
        ++human_links;
      } else {
        ASSERT_TRUE(objects.count(it.b)) << s.identifier;
        const Object& o = *objects[it.b];
        to = {o.x, o.y};
        to_yaw = o.yaw;
        lo = 0.5;
        hi = 3.0;
        ++object_links;
      }
      const Point2 d = to - from;
      const double dist = d.norm();
      EXPECT_GE(dist, lo - 1e-9) << s.identifier;
      EXPECT_LE(dist, hi + 1e-9) << s.identifier;
      // Ahead: along the human's heading. Facing: the partner's heading points back at it.
      EXPECT_LT(angleDiff(std::atan2(d.y(), d.x()), h.yaw), 1e-9) << s.identifier;
      EXPECT_LT(angleDiff(to_yaw, h.yaw + kPi), 1e-9) << s.identifier;
    }
    // Human-human links in both directions, human-object links once.
    for (const auto& [a, b] : listed) {
      if (humans.count(b)) {
        EXPECT_TRUE(listed.count({b, a})) << s.identifier;
      } else {
        EXPECT_FALSE(listed.count({b, a})) << s.identifier;
      }
    }
  }
  EXPECT_GT(human_links, 500);
  EXPECT_GT(object_links, 500);
}

// ---- Scene files (what `sngnn2d generate` writes) ------------------------------------------

class TempFile {
 public:
  explicit TempFile(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              (name + "-" +
               std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()))) {}
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::vector<std::string> readLines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(SceneFile, WritesJsonLinesThatParseBackIntoTheGeneratedScenes) {
  TempFile file("sngnn2d-generate-test.jsonl");
  constexpr std::uint64_t start = 40, count = 60;
  std::uint64_t last_written = 0;
  writeSceneFile(file.path(), 7, start, count, {}, [&](std::uint64_t written, std::uint64_t n) {
    EXPECT_EQ(written, last_written + 1);
    EXPECT_EQ(n, count);
    last_written = written;
  });
  EXPECT_EQ(last_written, count);
  const std::vector<std::string> lines = readLines(file.path());
  ASSERT_EQ(lines.size(), count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const Scene parsed = parseSocNav1(lines[i]);
    const Scene expected = generateScene(7, start + i);
    EXPECT_TRUE(sameScene(parsed, expected, 1e-6)) << "line " << i + 1;
    EXPECT_FALSE(checkScene(parsed).has_value()) << "line " << i + 1;
  }
}

TEST(SceneFile, PiecesConcatenateToTheWhole) {
  TempFile whole("sngnn2d-generate-whole.jsonl");
  TempFile part("sngnn2d-generate-part.jsonl");
  writeSceneFile(whole.path(), 3, 0, 10);
  writeSceneFile(part.path(), 3, 6, 4);
  const auto a = readLines(whole.path());
  const auto b = readLines(part.path());
  ASSERT_EQ(a.size(), 10u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(a[6 + i], b[i]);
}

// The bytes `sngnn2d generate` writes without --motion, pinned to what the code wrote before
// motion and velocities existed (size and zlib CRC-32 recorded with that code: the spec rooms of
// seed 7, and the socnav1 rooms of seed 2025 that the dynamic set is drawn from).
TEST(SceneFile, WithoutMotionTheFileIsByteForByteThatOfEarlierVersions) {
  const auto bytesOf = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
  };
  TempFile spec("sngnn2d-generate-spec7.jsonl");
  writeSceneFile(spec.path(), 7, 0, 200);
  const std::vector<std::uint8_t> a = bytesOf(spec.path());
  EXPECT_EQ(a.size(), 177798u);
  EXPECT_EQ(crc32(a.data(), a.size()), 0xe2bb834aU);
  GeneratorOptions socnav1_rooms;
  socnav1_rooms.reject_plain_rectangles = true;
  socnav1_rooms.subtract_probability = 0.1;
  TempFile socnav("sngnn2d-generate-socnav2025.jsonl");
  writeSceneFile(socnav.path(), 2025, 0, 300, socnav1_rooms);
  const std::vector<std::uint8_t> b = bytesOf(socnav.path());
  EXPECT_EQ(b.size(), 284270u);
  EXPECT_EQ(crc32(b.data(), b.size()), 0xb027f65cU);
  const std::string text(b.begin(), b.end());
  EXPECT_EQ(text.find("\"vx\""), std::string::npos);
}

TEST(SceneFile, RejectsAnUnwritableFileAndAnOverflowingRange) {
  EXPECT_THROW(writeSceneFile("/nonexistent-dir/x.jsonl", 1, 0, 1), FileError);
  TempFile file("sngnn2d-generate-overflow.jsonl");
  EXPECT_THROW(writeSceneFile(file.path(), 1, std::numeric_limits<std::uint64_t>::max(), 2),
               ConfigError);
  EXPECT_FALSE(std::filesystem::exists(file.path()));  // nothing written
}

// ---- Motion (MotionOptions) ------------------------------------------------------------------

GeneratorOptions withMotion() {
  GeneratorOptions g;
  g.reject_plain_rectangles = true;
  g.subtract_probability = 0.1;
  g.motion.enabled = true;
  return g;
}

/// Groups of a scene: for each human, the index of the lowest-indexed human linked to it through
/// human-human interactions; and whether its group has an object interaction.
struct SceneGroups {
  std::vector<std::size_t> root;
  std::vector<bool> at_object;
};
SceneGroups groupsOf(const Scene& s) {
  const std::size_t n = s.humans.size();
  SceneGroups g{std::vector<std::size_t>(n), std::vector<bool>(n, false)};
  std::map<EntityId, std::size_t> index;
  for (std::size_t i = 0; i < n; ++i) index[s.humans[i].id] = i;
  std::vector<std::set<std::size_t>> adjacent(n);
  std::vector<bool> busy(n, false);
  for (const Interaction& it : s.interactions) {
    const bool ha = index.count(it.a), hb = index.count(it.b);
    if (ha && hb) {
      adjacent[index[it.a]].insert(index[it.b]);
      adjacent[index[it.b]].insert(index[it.a]);
    } else if (ha) {
      busy[index[it.a]] = true;
    } else if (hb) {
      busy[index[it.b]] = true;
    }
  }
  std::vector<bool> seen(n, false);
  for (std::size_t i = 0; i < n; ++i) {  // flood fill from the lowest index of each group
    if (seen[i]) continue;
    std::vector<std::size_t> stack{i}, members;
    seen[i] = true;
    bool any_busy = false;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      members.push_back(k);
      any_busy = any_busy || busy[k];
      for (std::size_t j : adjacent[k]) {
        if (!seen[j]) {
          seen[j] = true;
          stack.push_back(j);
        }
      }
    }
    for (std::size_t k : members) {
      g.root[k] = i;
      g.at_object[k] = any_busy;
    }
  }
  return g;
}

TEST(GeneratorMotion, OffByDefaultAndTheLayoutIsTheStaticOne) {
  EXPECT_FALSE(GeneratorOptions{}.motion.enabled);
  GeneratorOptions still = withMotion();
  still.motion.enabled = false;
  int walkers = 0;
  for (std::uint64_t k = 0; k < 100; ++k) {
    const Scene moving = generateScene(2025, k, withMotion());
    const Scene standing = generateScene(2025, k, still);
    for (const Human& h : standing.humans) {
      ASSERT_EQ(h.vx, 0.0);
      ASSERT_EQ(h.vy, 0.0);
    }
    Scene moving_stopped = moving;
    for (Human& h : moving_stopped.humans) {
      walkers += h.vx != 0.0 || h.vy != 0.0;
      h.vx = h.vy = 0.0;
    }
    EXPECT_TRUE(sameScene(moving_stopped, standing, 0.0)) << "scene " << k;
  }
  EXPECT_GT(walkers, 50);
}

TEST(GeneratorMotion, FollowsTheRules) {
  const MotionOptions m;
  int groups = 0, free_groups = 0, standing_free = 0;
  std::vector<double> noise;
  for (std::uint64_t k = 0; k < 1500; ++k) {
    const Scene s = generateScene(2025, k, withMotion());
    ASSERT_FALSE(checkScene(s).has_value()) << s.identifier;
    const SceneGroups g = groupsOf(s);
    for (std::size_t i = 0; i < s.humans.size(); ++i) {
      const Human& h = s.humans[i];
      const Human& first = s.humans[g.root[i]];
      // Every member of a group has its first member's velocity, bit for bit.
      ASSERT_EQ(h.vx, first.vx) << s.identifier << " human " << h.id;
      ASSERT_EQ(h.vy, first.vy) << s.identifier << " human " << h.id;
      const double speed = std::hypot(h.vx, h.vy);
      if (g.at_object[i]) {
        ASSERT_EQ(speed, 0.0) << s.identifier << ": a group at an object stands";
      }
      if (g.root[i] != i) continue;  // one count per group
      ++groups;
      if (g.at_object[i]) continue;
      ++free_groups;
      if (speed == 0.0) {
        ++standing_free;
        continue;
      }
      ASSERT_GE(speed, m.speed_min_mps - 1e-12) << s.identifier;
      ASSERT_LE(speed, m.speed_max_mps + 1e-12) << s.identifier;
      noise.push_back(std::remainder(std::atan2(h.vy, h.vx) - h.yaw, 2.0 * kPi));
    }
  }
  ASSERT_GT(free_groups, 1000);
  // Standing: Binomial(free_groups, 0.4) within 4 sigma.
  const double p = m.standing_fraction;
  EXPECT_NEAR(standing_free, p * free_groups, 4.0 * std::sqrt(free_groups * p * (1.0 - p)))
      << standing_free << " of " << free_groups << " free groups stand";
  // Direction: heading of the first member plus N(0, 0.3): mean near 0, sd near 0.3.
  double mean = 0.0, sq = 0.0;
  for (double d : noise) mean += d;
  mean /= static_cast<double>(noise.size());
  for (double d : noise) sq += (d - mean) * (d - mean);
  const double sd = std::sqrt(sq / static_cast<double>(noise.size() - 1));
  std::cout << "[ generator ] motion: " << groups << " groups, " << free_groups << " free, "
            << standing_free << " of them standing; direction noise mean " << mean << " sd " << sd
            << "\n";
  EXPECT_NEAR(mean, 0.0, 4.0 * m.direction_sigma_rad / std::sqrt(noise.size()));
  EXPECT_NEAR(sd, m.direction_sigma_rad, 0.03);
}

TEST(GeneratorMotion, OptionsAreUsedAndChecked) {
  GeneratorOptions all_walk = withMotion();
  all_walk.motion.standing_fraction = 0.0;
  all_walk.motion.speed_min_mps = all_walk.motion.speed_max_mps = 0.8;
  all_walk.motion.direction_sigma_rad = 0.0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const Scene s = generateScene(3, k, all_walk);
    const SceneGroups g = groupsOf(s);
    for (std::size_t i = 0; i < s.humans.size(); ++i) {
      if (g.at_object[i]) continue;
      const Human& h = s.humans[i];
      EXPECT_NEAR(std::hypot(h.vx, h.vy), 0.8, 1e-12);
      EXPECT_NEAR(std::remainder(std::atan2(h.vy, h.vx) - s.humans[g.root[i]].yaw, 2 * kPi), 0.0,
                  1e-12);
    }
  }
  const auto bad = [](auto change) {
    GeneratorOptions g = withMotion();
    change(g.motion);
    EXPECT_THROW(validateGeneratorOptions(g), ConfigError);
  };
  bad([](MotionOptions& m) { m.standing_fraction = 1.5; });
  bad([](MotionOptions& m) { m.speed_min_mps = 0.0; });
  bad([](MotionOptions& m) { m.speed_max_mps = 0.2; });   // below the minimum
  bad([](MotionOptions& m) { m.speed_max_mps = 25.0; });  // above SceneLimits::max_speed_mps
  bad([](MotionOptions& m) { m.direction_sigma_rad = -0.1; });
}

TEST(GeneratorMotion, VelocitiesSurviveTheSceneFile) {
  TempFile file("sngnn2d-generate-motion.jsonl");
  writeSceneFile(file.path(), 2025, 10, 30, withMotion());
  const std::vector<std::string> lines = readLines(file.path());
  ASSERT_EQ(lines.size(), 30u);
  bool any = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Scene expected = generateScene(2025, 10 + i, withMotion());
    EXPECT_TRUE(sameScene(parseSocNav1(lines[i]), expected, 1e-9)) << "line " << i + 1;
    any = any || lines[i].find("\"vx\"") != std::string::npos;
  }
  EXPECT_TRUE(any);
}

// ---- Against the real data ----------------------------------------------------------------

std::filesystem::path socnav1Dir() {
  if (const char* env = std::getenv("SNGNN2D_SOCNAV1_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return SNGNN2D_SOCNAV1_DIR;
}

TEST_F(GeneratorStats, MeanHumansPerSceneIsCloseToSocNav1Train) {
  const std::filesystem::path train = socnav1Dir() / "train.jsonl";
  if (!std::filesystem::exists(train)) {
    GTEST_SKIP() << "SocNav1 not found at " << train
                 << " (set SNGNN2D_SOCNAV1_DIR to the directory holding train.jsonl)";
  }
  const std::vector<SocNav1Record> records = readSocNav1File(train);
  double real_humans = 0.0, real_objects = 0.0;
  std::size_t real_scenes = 0;
  for (const SocNav1Record& r : records) {
    if (!r.scene) continue;
    real_humans += static_cast<double>(r.scene->humans.size());
    real_objects += static_cast<double>(r.scene->objects.size());
    ++real_scenes;
  }
  ASSERT_GT(real_scenes, records.size() * 9 / 10) << "most SocNav1 lines parse";
  double gen_humans = 0.0, gen_objects = 0.0;
  for (const GeneratedScene& g : scenes()) {
    gen_humans += static_cast<double>(g.scene.humans.size());
    gen_objects += static_cast<double>(g.scene.objects.size());
  }
  const double real_mean = real_humans / static_cast<double>(real_scenes);
  const double gen_mean = gen_humans / static_cast<double>(scenes().size());
  std::cout << "[ generator ] mean humans per scene: generated " << gen_mean << " ("
            << scenes().size() << " scenes), SocNav1 train " << real_mean << " (" << real_scenes
            << " scenes); objects " << gen_objects / static_cast<double>(scenes().size()) << " vs "
            << real_objects / static_cast<double>(real_scenes) << "\n";
  RecordProperty("generated_mean_humans", std::to_string(gen_mean));
  RecordProperty("socnav1_train_mean_humans", std::to_string(real_mean));
  EXPECT_LE(gen_mean, 1.5 * real_mean);
  EXPECT_GE(gen_mean, real_mean / 1.5);
}

}  // namespace
}  // namespace sngnn2d::training
