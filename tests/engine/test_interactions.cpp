// Tests of engine/src/interactions.cpp: the detector on scenes whose answer is obvious (pairs
// facing or turning away, a ring of three, a walking pair, a person at a table), the
// positions-only rule, the output's form, the scoring, the parameter checks, and the floors of
// precision and recall on SocNav1's dev split when the data is present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/interactions.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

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

Object object(EntityId id, double x, double y, double yaw = 0.0) {
  Object o;
  o.id = id;
  o.x = x;
  o.y = y;
  o.yaw = yaw;
  return o;
}

/// The yaw of a person at (x, y) facing the point (tx, ty).
double facing(double x, double y, double tx, double ty) {
  return std::atan2(ty - y, tx - x);
}

using Pair = std::pair<EntityId, EntityId>;

/// Undirected pairs of a list of interactions.
std::set<Pair> pairsOf(const std::vector<Interaction>& links) {
  std::set<Pair> out;
  for (const Interaction& l : links) out.insert({std::min(l.a, l.b), std::max(l.a, l.b)});
  return out;
}

// ---- Human-human ------------------------------------------------------------------------------

TEST(Interactions, TwoPeopleFacingEachOtherOneMetreApartInteract) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 2.0, 0.5, 0.0), human(2, 3.0, 0.5, kPi)};
  const std::vector<Interaction> links = detectInteractions(s);
  EXPECT_EQ(pairsOf(links), (std::set<Pair>{{1, 2}}));
  // Both directions, as SocNav1 lists human-human links.
  ASSERT_EQ(links.size(), 2u);
  EXPECT_EQ(links[0].a, 1);
  EXPECT_EQ(links[0].b, 2);
  EXPECT_EQ(links[1].a, 2);
  EXPECT_EQ(links[1].b, 1);
}

TEST(Interactions, BackToBackDoNotInteract) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 2.0, 0.5, kPi), human(2, 3.0, 0.5, 0.0)};
  EXPECT_TRUE(detectInteractions(s).empty());
}

TEST(Interactions, SideBySideFacingTheSameWayDoNotInteract) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 2.0, 0.5, 0.0), human(2, 2.0, -0.5, 0.0)};
  EXPECT_TRUE(detectInteractions(s).empty());
}

TEST(Interactions, OneFacingTheOthersBackDoesNotInteract) {
  Scene s;
  s.humans =
      std::vector<Human>{human(1, 2.0, 0.0, 0.0), human(2, 3.0, 0.0, 0.0)};  // 1 looks at 2's back
  EXPECT_TRUE(detectInteractions(s).empty());
}

TEST(Interactions, TriangleGroupGivesAllThreePairs) {
  // Three people on a circle of radius 0.8 m around (2, 1), each facing the centre.
  const double cx = 2.0, cy = 1.0, r = 0.8;
  Scene s;
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * kPi * k / 3.0 + 0.3;
    const double x = cx + r * std::cos(a), y = cy + r * std::sin(a);
    s.humans.push_back(human(10 + k, x, y, facing(x, y, cx, cy)));
  }
  EXPECT_EQ(pairsOf(detectInteractions(s)), (std::set<Pair>{{10, 11}, {10, 12}, {11, 12}}));
  const std::vector<std::vector<EntityId>> groups = detectGroups(s);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0], (std::vector<EntityId>{10, 11, 12}));
}

TEST(Interactions, TriangleGroupWithNoisyHeadingsAndAnOnlooker) {
  // The ring of three with headings 10 deg off, and a fourth person 1.5 m behind one member,
  // looking the other way: the three, not the fourth.
  const double cx = 0.0, cy = 2.0, r = 0.7;
  const double noise[3] = {10 * kDeg, -10 * kDeg, 5 * kDeg};
  Scene s;
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * kPi * k / 3.0;
    const double x = cx + r * std::cos(a), y = cy + r * std::sin(a);
    s.humans.push_back(human(k + 1, x, y, facing(x, y, cx, cy) + noise[k]));
  }
  s.humans.push_back(human(4, cx + r + 1.5, cy, 0.0));
  EXPECT_EQ(pairsOf(detectInteractions(s)), (std::set<Pair>{{1, 2}, {1, 3}, {2, 3}}));
}

TEST(Interactions, SquareGroupOfFour) {
  Scene s;
  const double cx = 1.0, cy = -1.0, r = 0.9;
  for (int k = 0; k < 4; ++k) {
    const double a = kPi / 2.0 * k + 0.2;
    const double x = cx + r * std::cos(a), y = cy + r * std::sin(a);
    s.humans.push_back(human(k + 1, x, y, facing(x, y, cx, cy)));
  }
  EXPECT_EQ(detectGroups(s), (std::vector<std::vector<EntityId>>{{1, 2, 3, 4}}));
  EXPECT_EQ(pairsOf(detectInteractions(s)).size(), 6u);
}

TEST(Interactions, NoisyRingsOfThreeToSixAreOneGroup) {
  // Rings of radius 0.5-1.5 m, every heading off its centre by N(0, 10 deg): found whole in 97 %
  // (three people) to 99.7 % (four to six) of 400 rings each with the defaults; the floor leaves
  // room for the draw, not for a detector that splits rings.
  Rng rng(7);
  for (int n = 3; n <= 6; ++n) {
    int whole = 0;
    constexpr int kRings = 400;
    for (int t = 0; t < kRings; ++t) {
      const double r = rng.uniform(0.5, 1.5), phase = rng.uniform(0.0, 2.0 * kPi);
      Scene s;
      for (int k = 0; k < n; ++k) {
        const double a = phase + 2.0 * kPi * k / n;
        const double x = 2.0 + r * std::cos(a), y = r * std::sin(a);
        s.humans.push_back(human(k + 1, x, y, facing(x, y, 2.0, 0.0) + rng.normal(0.0, 10 * kDeg)));
      }
      if (detectGroups(s).size() == 1) ++whole;
    }
    EXPECT_GE(whole, kRings * 93 / 100) << "rings of " << n;
  }
}

TEST(Interactions, TwoSeparateConversations) {
  Scene s;
  s.humans = std::vector<Human>{
      human(1, 0.0, 0.0, 0.0), human(2, 1.2, 0.0, kPi),           // pair at the origin
      human(3, 5.0, 3.0, kPi / 2), human(4, 5.0, 4.0, -kPi / 2),  // pair further away
      human(5, 2.5, -2.0, 1.0)};                                  // alone
  EXPECT_EQ(pairsOf(detectInteractions(s)), (std::set<Pair>{{1, 2}, {3, 4}}));
  EXPECT_EQ(detectGroups(s), (std::vector<std::vector<EntityId>>{{1, 2}, {3, 4}, {5}}));
}

TEST(Interactions, FarApartFacingEachOtherDoNotInteract) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0), human(2, 6.0, 0.0, kPi)};
  EXPECT_TRUE(detectInteractions(s).empty());
}

TEST(Interactions, ThresholdsDecide) {
  // 2 m apart, each turned 15 deg the same way (parallel heading lines 0.52 m apart, so no
  // centre lies on both): in at the defaults, out with a 10 deg limit or a 0.9 m radius.
  Scene s;
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, 15 * kDeg), human(2, 2.0, 0.0, kPi + 15 * kDeg)};
  EXPECT_EQ(pairsOf(detectInteractions(s)).size(), 1u);
  InteractionParams narrow;
  narrow.max_facing_error_rad = 10 * kDeg;
  EXPECT_TRUE(detectInteractions(s, narrow).empty());
  InteractionParams close;
  close.max_centre_distance_m = 0.9;
  EXPECT_TRUE(detectInteractions(s, close).empty());
}

// ---- Motion -----------------------------------------------------------------------------------

TEST(Interactions, WalkingAwayIsNotAConversation) {
  // 2 faces 1 and 1 faces 2, but 1 walks away at 1 m/s.
  Scene s;
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0, -1.0, 0.0), human(2, 1.0, 0.0, kPi)};
  EXPECT_TRUE(detectInteractions(s).empty());
}

TEST(Interactions, WalkingSideBySideIsAGroup) {
  Scene s;
  s.humans =
      std::vector<Human>{human(1, 1.0, 0.4, 0.0, 1.2, 0.0), human(2, 1.1, -0.4, 0.0, 1.15, 0.05),
                         human(3, 1.0, -2.5, kPi, -1.2, 0.0)};  // a stranger walking the other way
  EXPECT_EQ(pairsOf(detectInteractions(s)), (std::set<Pair>{{1, 2}}));
  InteractionParams alone;
  alone.walking_groups = false;
  EXPECT_TRUE(detectInteractions(s, alone).empty());
}

TEST(Interactions, WalkersAtDifferentVelocitiesAreNotAGroup) {
  Scene s;
  s.humans =
      std::vector<Human>{human(1, 1.0, 0.4, 0.0, 1.2, 0.0), human(2, 1.0, -0.4, 0.0, 0.6, 0.0)};
  EXPECT_TRUE(detectInteractions(s).empty());
}

// ---- Human-object -----------------------------------------------------------------------------

TEST(Interactions, StillPersonFacingATableIsUsingIt) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 1.0, 1.0, 0.0)};
  s.objects = std::vector<Object>{object(7, 1.8, 1.0)};
  const std::vector<Interaction> links = detectInteractions(s);
  ASSERT_EQ(links.size(), 1u);  // once, human first, as SocNav1 lists them
  EXPECT_EQ(links[0].a, 1);
  EXPECT_EQ(links[0].b, 7);
}

TEST(Interactions, PersonTurnedAwayOrWalkingPastATableIsNotUsingIt) {
  Scene away;
  away.humans = std::vector<Human>{human(1, 1.0, 1.0, kPi)};
  away.objects = std::vector<Object>{object(7, 1.8, 1.0)};
  EXPECT_TRUE(detectInteractions(away).empty());
  Scene walking;
  walking.humans = std::vector<Human>{human(1, 1.0, 1.0, 0.0, 1.0, 0.0)};
  walking.objects = std::vector<Object>{object(7, 1.8, 1.0)};
  EXPECT_TRUE(detectInteractions(walking).empty());
}

TEST(Interactions, FarAwayGivesNothing) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0), human(2, 0.0, 8.0, -kPi / 2)};
  s.objects = std::vector<Object>{object(3, 9.0, 0.0)};
  EXPECT_TRUE(detectInteractions(s).empty());
}

TEST(Interactions, OnePersonUsesTheObjectItFacesMost) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0)};
  s.objects = std::vector<Object>{object(5, 1.0, 0.25),
                                  object(6, 2.0, 0.0)};  // 14 deg off, and straight ahead
  EXPECT_EQ(pairsOf(detectInteractions(s)), (std::set<Pair>{{1, 6}}));
}

TEST(Interactions, OneFocusPerPerson) {
  // 2 faces 1; 1 faces a laptop straight on, 2 only 22 deg off its heading: 1 attends to the
  // laptop, which leaves 2 alone. Without one focus per person: the pair and the laptop.
  Scene s;
  s.humans =
      std::vector<Human>{human(1, 0.0, 0.0, 0.0), human(2, 1.2, 0.5, facing(1.2, 0.5, 0, 0))};
  s.objects = std::vector<Object>{object(3, 0.8, 0.0)};
  EXPECT_EQ(pairsOf(detectInteractions(s)), (std::set<Pair>{{1, 3}}));
  InteractionParams both;
  both.one_focus_per_person = false;
  EXPECT_EQ(pairsOf(detectInteractions(s, both)), (std::set<Pair>{{1, 2}, {1, 3}}));
  // Facing the partner straight on, with the laptop behind the partner: the conversation wins.
  Scene t;
  t.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0), human(2, 1.0, 0.0, kPi)};
  t.objects = std::vector<Object>{object(3, 1.6, 0.0)};
  EXPECT_EQ(pairsOf(detectInteractions(t)), (std::set<Pair>{{1, 2}}));
}

// ---- Positions only ---------------------------------------------------------------------------

TEST(Interactions, WithoutHeadingsMutualNearestPeopleInteract) {
  Scene s;
  // 1 and 2 are each other's nearest (1 m); 3 is nearest to 2 but 2 is nearer to 1; 4 is alone.
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, kPi), human(2, 1.0, 0.0, 0.0),
                                human(3, 1.0, 2.2, 0.0), human(4, 6.0, 6.0, 0.0)};
  InteractionParams p;
  p.use_headings = false;  // the back-to-back yaws are ignored
  EXPECT_EQ(pairsOf(detectInteractions(s, p)), (std::set<Pair>{{1, 2}}));
  // With the yaws, 1 and 2 stand back to back.
  EXPECT_TRUE(pairsOf(detectInteractions(s)).empty());
}

TEST(Interactions, WithoutHeadingsANearerObjectTakesThePerson) {
  Scene s;
  s.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0), human(2, 1.5, 0.0, 0.0)};
  s.objects = std::vector<Object>{object(9, -0.6, 0.0)};  // nearer to 1 than 2 is
  InteractionParams p;
  p.use_headings = false;
  EXPECT_EQ(pairsOf(detectInteractions(s, p)), (std::set<Pair>{{1, 9}}));
}

TEST(Interactions, ObservationsMixKnownAndUnknownHeadings) {
  // 1 faces 2; 2's heading is unknown and 1 is its nearest: a pair.
  std::vector<PersonObservation> people(2);
  people[0].id = 1;
  people[0].yaw = 0.0;
  people[1].id = 2;
  people[1].x = 1.5;
  EXPECT_EQ(pairsOf(detectInteractions(people, {})), (std::set<Pair>{{1, 2}}));
  people[0].yaw = kPi;  // 1 turns away: its heading now speaks against
  EXPECT_TRUE(detectInteractions(people, {}).empty());
}

// ---- Form of the output -----------------------------------------------------------------------

TEST(Interactions, GroupsAreAPartitionInInputOrder) {
  Scene s;
  s.humans = std::vector<Human>{human(8, 3.0, 3.0, 0.0), human(3, 0.0, 0.0, 0.0),
                                human(5, 1.0, 0.0, kPi), human(1, -3.0, 2.0, 0.0)};
  s.humans[0].x = std::nan("");  // not usable: a group of its own
  EXPECT_EQ(detectGroups(s), (std::vector<std::vector<EntityId>>{{8}, {3, 5}, {1}}));
}

TEST(Interactions, SceneInteractionsAreIgnoredAndResultsDeterministic) {
  Scene s;
  s.humans =
      std::vector<Human>{human(1, 0.0, 0.0, 0.0), human(2, 1.0, 0.0, kPi), human(3, 3.0, 3.0, 0.0)};
  s.objects = std::vector<Object>{object(4, 4.0, 3.0)};
  const std::vector<Interaction> first = detectInteractions(s);
  s.interactions = {{1, 3}, {3, 1}, {2, 4}};
  const std::vector<Interaction> second = detectInteractions(s);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].a, second[k].a);
    EXPECT_EQ(first[k].b, second[k].b);
  }
  EXPECT_EQ(pairsOf(first), (std::set<Pair>{{1, 2}, {3, 4}}));
  // The result is a valid scene's interaction list.
  s.interactions = first;
  EXPECT_EQ(checkScene(s), std::nullopt);
}

TEST(Interactions, ParamsAreValidated) {
  EXPECT_NO_THROW(InteractionParams{}.validate());
  auto throwsFor = [](auto change) {
    InteractionParams p;
    change(p);
    EXPECT_THROW(p.validate(), ConfigError);
    Scene s;
    s.humans = std::vector<Human>{human(1, 0.0, 0.0, 0.0)};
    EXPECT_THROW(detectInteractions(s, p), ConfigError);
  };
  throwsFor([](InteractionParams& p) { p.max_facing_error_rad = 0.0; });
  throwsFor([](InteractionParams& p) { p.max_facing_error_rad = 4.0; });
  throwsFor([](InteractionParams& p) { p.max_centre_distance_m = -1.0; });
  throwsFor([](InteractionParams& p) { p.max_radius_ratio = 0.9; });
  throwsFor([](InteractionParams& p) { p.max_centre_offset = std::nan(""); });
  throwsFor([](InteractionParams& p) { p.proximity_min_distance_m = 3.5; });
  throwsFor([](InteractionParams& p) { p.still_max_speed_mps = -0.1; });
  throwsFor([](InteractionParams& p) { p.object_max_facing_error_rad = -1.0; });
  try {
    InteractionParams p;
    p.walking_max_distance_m = 0.0;
    p.validate();
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("walking_max_distance_m"), std::string::npos) << e.what();
  }
}

// ---- Scoring ----------------------------------------------------------------------------------

TEST(InteractionScores, CountsUndirectedPairsByKind) {
  Scene labelled;
  labelled.humans = std::vector<Human>{human(1, 0, 0, 0), human(2, 1, 0, 0), human(3, 2, 0, 0),
                                       human(4, 3, 0, 0)};
  labelled.objects = std::vector<Object>{object(5, 0, 1), object(6, 0, 2)};
  labelled.interactions = {{1, 2}, {2, 1}, {3, 4}, {4, 3}, {1, 5}};
  // Detected: 1-2 (one direction only), 2-3 (wrong), 5-1 (reversed), 4-6 (wrong), junk.
  const std::vector<Interaction> detected = {{1, 2}, {2, 3}, {3, 2},  {5, 1},
                                             {4, 6}, {5, 6}, {1, 99}, {3, 3}};
  const InteractionScores s = scoreInteractions(labelled, detected);
  EXPECT_EQ(s.human_human.true_positives, 1u);
  EXPECT_EQ(s.human_human.false_positives, 1u);
  EXPECT_EQ(s.human_human.false_negatives, 1u);
  EXPECT_EQ(s.human_object.true_positives, 1u);
  EXPECT_EQ(s.human_object.false_positives, 1u);
  EXPECT_EQ(s.human_object.false_negatives, 0u);
  EXPECT_DOUBLE_EQ(s.human_human.precision(), 0.5);
  EXPECT_DOUBLE_EQ(s.human_human.recall(), 0.5);
  EXPECT_DOUBLE_EQ(s.human_object.recall(), 1.0);
  EXPECT_NEAR(s.human_object.f1(), 2.0 / 3.0, 1e-12);
  InteractionScores sum = s;
  sum += s;
  EXPECT_EQ(sum.human_human.true_positives, 2u);
  EXPECT_EQ(sum.human_object.false_positives, 2u);
  EXPECT_TRUE(std::isnan(PairCounts{}.precision()));
  EXPECT_TRUE(std::isnan(PairCounts{}.recall()));
}

// ---- SocNav1 ----------------------------------------------------------------------------------

/// Where the SocNav1 JSON-lines files are: $SNGNN2D_SOCNAV1_DIR, else the compile definition.
std::filesystem::path socnav1Dir() {
  if (const char* dir = std::getenv("SNGNN2D_SOCNAV1_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return SNGNN2D_SOCNAV1_DIR;
}

/// Pair counts of the detector over every scene of a SocNav1 file.
InteractionScores scoreFile(const std::filesystem::path& file, const InteractionParams& params) {
  InteractionScores total;
  for (const SocNav1Record& record : readSocNav1File(file)) {
    EXPECT_TRUE(record.scene.has_value()) << "line " << record.line_number << ": " << record.error;
    if (!record.scene) continue;
    total += scoreInteractions(*record.scene, detectInteractions(*record.scene, params));
  }
  return total;
}

std::optional<std::filesystem::path> devFile() {
  std::filesystem::path file = socnav1Dir() / "dev.jsonl";
  if (!std::filesystem::is_regular_file(file)) return std::nullopt;
  return file;
}

std::string missingDataMessage() {
  return "SocNav1 not found at " + socnav1Dir().string() +
         "; fetch it with scripts/fetch-socnav1.sh";
}

// Floors: the dev figures measured with the defaults (docs/engine.md, "Interactions from
// positions") minus a margin of about 0.04 (dev holds some 550 pairs of each kind, so a
// proportion near 0.95 has a standard error of about 0.01): a change that loses more than that
// fails here.
TEST(InteractionsSocNav1, DevPrecisionAndRecallWithTrueHeadings) {
  const auto file = devFile();
  if (!file) GTEST_SKIP() << missingDataMessage();
  const InteractionScores s = scoreFile(*file, InteractionParams{});
  ASSERT_GT(s.human_human.labelled(), 300u);
  ASSERT_GT(s.human_object.labelled(), 300u);
  // Measured: human-human 0.962 / 0.975, human-object 0.898 / 1.000.
  EXPECT_GE(s.human_human.precision(), 0.92);
  EXPECT_GE(s.human_human.recall(), 0.94);
  EXPECT_GE(s.human_object.precision(), 0.86);
  EXPECT_GE(s.human_object.recall(), 0.96);
}

// Positions only (as people_msgs gives people): far weaker, and the floors guard that.
TEST(InteractionsSocNav1, DevPrecisionAndRecallWithHeadingsHidden) {
  const auto file = devFile();
  if (!file) GTEST_SKIP() << missingDataMessage();
  InteractionParams params;
  params.use_headings = false;
  const InteractionScores s = scoreFile(*file, params);
  // Measured: human-human 0.400 / 0.363, human-object 0.646 / 0.418; margin about 0.05 (the
  // standard error is about 0.02).
  EXPECT_GE(s.human_human.precision(), 0.35);
  EXPECT_GE(s.human_human.recall(), 0.31);
  EXPECT_GE(s.human_object.precision(), 0.59);
  EXPECT_GE(s.human_object.recall(), 0.36);
}

}  // namespace
}  // namespace sngnn2d
