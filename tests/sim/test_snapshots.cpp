// Simulator snapshots (snapshots.hpp): dynamic scenes of the social-force walkers.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/snapshots.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sim = sngnn2d::sim;

namespace {

sim::SnapshotSpec smallSpec() {
  sim::SnapshotSpec spec;
  spec.scenarios = {"B", "crossing"};
  spec.episodes = 3;
  spec.seed = 11;
  spec.duration_s = 8.0;
  return spec;
}

}  // namespace

TEST(SimSnapshots, EverySnapshotHasAWalkerInTheMapAndIsValid) {
  const auto scenes = sim::walkerSnapshots(smallSpec());
  ASSERT_GT(scenes.size(), 5u);
  std::set<std::string> ids;
  for (const sngnn2d::Scene& s : scenes) {
    SCOPED_TRACE(s.identifier);
    EXPECT_TRUE(ids.insert(s.identifier).second) << "identifier used twice";
    EXPECT_NO_THROW(sngnn2d::validateScene(s));
    bool walker = false;
    for (const sngnn2d::Human& h : s.humans) {
      walker |= std::hypot(h.vx, h.vy) > 0.1 && std::abs(h.x) < 4.0 && std::abs(h.y) < 4.0;
    }
    EXPECT_TRUE(walker);
    // The velocities survive the JSON-lines format the bootstrap reads.
    const sngnn2d::Scene back = sngnn2d::parseSocNav1(sngnn2d::toSocNav1(s));
    ASSERT_EQ(back.humans.size(), s.humans.size());
    for (std::size_t i = 0; i < s.humans.size(); ++i) {
      EXPECT_NEAR(back.humans[i].vx, s.humans[i].vx, 1e-3);
      EXPECT_NEAR(back.humans[i].vy, s.humans[i].vy, 1e-3);
    }
  }
}

TEST(SimSnapshots, DeterministicAndTimedAsAsked) {
  const auto a = sim::walkerSnapshots(smallSpec());
  const auto b = sim::walkerSnapshots(smallSpec());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].identifier, b[i].identifier);
    EXPECT_EQ(sngnn2d::toSocNav1(a[i]), sngnn2d::toSocNav1(b[i]));
  }
  // first 1 s, every 2 s, up to 8 s: times 1, 3, 5, 7 s -> "-10", "-30", "-50", "-70".
  for (const sngnn2d::Scene& s : a) {
    const std::string t = s.identifier.substr(s.identifier.rfind('-') + 1);
    EXPECT_TRUE(t == "10" || t == "30" || t == "50" || t == "70") << s.identifier;
  }
}

TEST(SimSnapshots, BadSpecsAreRefusedByName) {
  const auto refused = [](auto edit, const std::string& field) {
    sim::SnapshotSpec spec = smallSpec();
    edit(spec);
    try {
      sim::walkerSnapshots(spec);
      ADD_FAILURE() << field << " accepted";
    } catch (const sngnn2d::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](sim::SnapshotSpec& s) { s.episodes = 0; }, "episodes");
  refused([](sim::SnapshotSpec& s) { s.every_s = 0.0; }, "every_s");
  refused([](sim::SnapshotSpec& s) { s.duration_s = 0.5; }, "duration_s");
  refused([](sim::SnapshotSpec& s) { s.scenarios = {"sideways"}; }, "sideways");
}
