// Rendezvous assignment of robots over fleet members (fleet.hpp): no DDS.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <stdexcept>

#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/fleet.hpp"
#include "sngnn2d/errors.hpp"
#include "temp_dir.hpp"

namespace sngnn2d::component {
namespace {

std::vector<std::string> robots(int n) {
  std::vector<std::string> r;
  for (int i = 0; i < n; ++i) r.push_back("robot" + std::to_string(i));
  return r;
}

std::map<std::string, int> primariesPerNode(const std::vector<std::string>& rs,
                                            const std::vector<std::string>& nodes) {
  std::map<std::string, int> n;
  for (const auto& node : nodes) n[node] = 0;
  for (const auto& r : rs) ++n[assignRobot(r, nodes).primary];
  return n;
}

TEST(FleetAssign, WeightIsAFixedFunctionOfBothNames) {
  // Fixed values: every node, every build, every machine must agree on them.
  EXPECT_EQ(rendezvousWeight("robot0", "node-a"), rendezvousWeight("robot0", "node-a"));
  EXPECT_NE(rendezvousWeight("robot0", "node-a"), rendezvousWeight("robot0", "node-b"));
  EXPECT_NE(rendezvousWeight("ab", "c"), rendezvousWeight("a", "bc"));
  EXPECT_EQ(rendezvousWeight("", ""), rendezvousWeight("", ""));
  std::printf("rendezvousWeight(robot0, node-a) = %016llx\n",
              static_cast<unsigned long long>(rendezvousWeight("robot0", "node-a")));
}

TEST(FleetAssign, PrimaryAndBackupAreTheTwoHighestWeights) {
  const std::vector<std::string> nodes = {"n1", "n2", "n3", "n4"};
  for (const auto& r : robots(50)) {
    std::vector<std::string> sorted = nodes;
    std::sort(sorted.begin(), sorted.end(), [&](const std::string& a, const std::string& b) {
      return rendezvousWeight(r, a) > rendezvousWeight(r, b);
    });
    const FleetAssignment a = assignRobot(r, nodes);
    EXPECT_EQ(a.primary, sorted[0]) << r;
    EXPECT_EQ(a.backup, sorted[1]) << r;
    EXPECT_NE(a.primary, a.backup);
  }
}

TEST(FleetAssign, OrderAndDuplicatesOfMembersDoNotMatter) {
  // What makes the nodes agree: each one lists the members in its own discovery order.
  const std::vector<std::string> a = {"node-a", "node-b", "node-c"};
  const std::vector<std::string> b = {"node-c", "node-a", "node-b", "node-a"};
  for (const auto& r : robots(100)) EXPECT_EQ(assignRobot(r, a), assignRobot(r, b)) << r;
}

TEST(FleetAssign, OneMemberHasNoBackupAndNoMemberThrows) {
  EXPECT_EQ(assignRobot("robot1", {"solo"}), (FleetAssignment{"solo", ""}));
  EXPECT_THROW(assignRobot("robot1", {}), std::invalid_argument);
}

TEST(FleetAssign, ThirtyRobotsOnThreeNodesAreBalancedWithin30Percent) {
  // The names the fleet tests use (test_fleet.cpp): N = 30 robots, K = 3 nodes. With 30 robots
  // the count per node varies by about +-2.6 between name sets (binomial); these give 9/11/10
  // primaries and 12/9/9 backups ("fleet-a/b/c" would give 10/12/8 but 15/12/3 backups).
  const auto rs = robots(30);
  const std::vector<std::string> nodes = {"sngnn2d-a", "sngnn2d-b", "sngnn2d-c"};
  for (const auto& [node, n] : primariesPerNode(rs, nodes)) {
    std::printf("%s: %d primaries\n", node.c_str(), n);
    EXPECT_GE(n, 7) << node;  // 10 +- 30 %
    EXPECT_LE(n, 13) << node;
  }
  std::map<std::string, int> backups;
  for (const auto& r : rs) ++backups[assignRobot(r, nodes).backup];
  for (const auto& [node, n] : backups) {
    EXPECT_GE(n, 7) << node;
    EXPECT_LE(n, 13) << node;
  }
}

TEST(FleetAssign, ThousandRobotsSpreadEvenlyOverTenNodes) {
  const auto rs = robots(1000);
  std::vector<std::string> nodes;
  for (int i = 0; i < 10; ++i) nodes.push_back("node" + std::to_string(i));
  for (const auto& [node, n] : primariesPerNode(rs, nodes)) {
    EXPECT_GE(n, 70) << node;
    EXPECT_LE(n, 130) << node;
  }
}

TEST(FleetAssign, AJoinMovesOnlyRobotsToTheNewNode) {
  const auto rs = robots(300);
  const std::vector<std::string> three = {"fleet-a", "fleet-b", "fleet-c"};
  std::vector<std::string> four = three;
  four.push_back("fleet-d");
  int moved = 0;
  for (const auto& r : rs) {
    const auto before = assignRobot(r, three);
    const auto after = assignRobot(r, four);
    if (before.primary != after.primary) {
      ++moved;
      EXPECT_EQ(after.primary, "fleet-d") << r;  // never between two old nodes
    }
  }
  std::printf("join: %d of %zu robots changed primary (1/4 = %zu)\n", moved, rs.size(),
              rs.size() / 4);
  EXPECT_GE(moved, 50);  // 75 expected
  EXPECT_LE(moved, 100);
}

TEST(FleetAssign, ALeaveMovesOnlyTheLeaversRobotsAndItsBackupTakesOver) {
  const auto rs = robots(300);
  const std::vector<std::string> three = {"fleet-a", "fleet-b", "fleet-c"};
  const std::vector<std::string> two = {"fleet-a", "fleet-c"};
  int moved = 0;
  for (const auto& r : rs) {
    const auto before = assignRobot(r, three);
    const auto after = assignRobot(r, two);
    if (before.primary == "fleet-b") {
      ++moved;
      EXPECT_EQ(after.primary, before.backup) << r;  // the backup was already warm
    } else {
      EXPECT_EQ(after.primary, before.primary) << r;
    }
  }
  EXPECT_GE(moved, 70);  // 100 expected
  EXPECT_LE(moved, 130);
}

TEST(FleetView, RolesAndChangesAsMembersComeAndGo) {
  FleetView view("fleet-a");
  EXPECT_EQ(view.members(), std::vector<std::string>{"fleet-a"});
  const auto rs = robots(30);
  for (const auto& r : rs) EXPECT_EQ(view.role(r), FleetRole::kPrimary);  // alone: everything
  EXPECT_EQ(view.count(FleetRole::kPrimary), 30u);

  auto changes = view.setMembers({"fleet-c", "fleet-b", "", "fleet-b"});
  EXPECT_EQ(view.members(), (std::vector<std::string>{"fleet-a", "fleet-b", "fleet-c"}));
  EXPECT_EQ(changes.size(), 30u);  // every backup was empty
  std::size_t expected_moves = 0;
  for (const auto& r : rs) {
    const auto a = assignRobot(r, {"fleet-a", "fleet-b", "fleet-c"});
    if (a.primary != "fleet-a") ++expected_moves;
    EXPECT_EQ(view.role(r), a.primary == "fleet-a"  ? FleetRole::kPrimary
                            : a.backup == "fleet-a" ? FleetRole::kBackup
                                                    : FleetRole::kNone);
  }
  EXPECT_EQ(primaryMoves(changes), expected_moves);
  EXPECT_EQ(view.count(FleetRole::kPrimary) + view.count(FleetRole::kBackup) +
                view.count(FleetRole::kNone),
            30u);

  EXPECT_TRUE(view.setMembers({"fleet-b", "fleet-c"}).empty());  // the same set: nothing moves
  changes = view.setMembers({});                                 // the others left
  EXPECT_EQ(view.count(FleetRole::kPrimary), 30u);
  EXPECT_EQ(primaryMoves(changes), expected_moves);
}

// Robot ids come from the wire: past max_known a robot is answered but not cached, so a flood of
// new ids cannot grow the view, and the cached robots' changes are still reported.
TEST(FleetView, RobotsBeyondMaxKnownAreAnsweredNotCached) {
  FleetView view("fleet-a", 10);
  ASSERT_TRUE(view.setMembers({"fleet-b", "fleet-c"}).size() == 0u);
  const auto rs = robots(1000);
  for (const auto& r : rs) {
    const auto a = assignRobot(r, {"fleet-a", "fleet-b", "fleet-c"});
    EXPECT_EQ(view.assignment(r), a) << r;
  }
  EXPECT_EQ(view.knownRobots(), 10u);
  const auto changes = view.setMembers({"fleet-b"});
  EXPECT_LE(changes.size(), 10u);
  for (const auto& c : changes) {
    EXPECT_NE(std::find(rs.begin(), rs.begin() + 10, c.robot), rs.begin() + 10) << c.robot;
  }
  EXPECT_EQ(view.assignment(rs[999]), assignRobot(rs[999], {"fleet-a", "fleet-b"}));
}

TEST(FleetView, BadNamesThrow) {
  EXPECT_THROW(FleetView(""), std::invalid_argument);
  FleetView view("a");
  EXPECT_THROW(view.role(""), std::invalid_argument);
}

std::string validateError(const ComponentConfig& c) {
  try {
    validate(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FleetConfig, YamlKeysAreRead) {
  test::TempDir dir("fleet_config");
  const auto file = dir.path() / "node.yaml";
  std::ofstream(file) << "fleet: site-1\nfleet_lease_s: 0.25\nnode_name: n1\n"
                      << "topics: {fleet: my/fleet}\n";
  NodeConfig config;
  loadYamlConfig(file, config);
  EXPECT_EQ(config.component.fleet, "site-1");
  EXPECT_DOUBLE_EQ(config.component.fleet_lease_s, 0.25);
  EXPECT_EQ(config.component.topics.fleet, "my/fleet");
  EXPECT_EQ(validateError(config.component), "");
}

TEST(FleetConfig, BadValuesNameTheFieldAndTheValue) {
  ComponentConfig c;
  c.fleet = "bad name";
  EXPECT_NE(validateError(c).find("fleet = 'bad name'"), std::string::npos) << validateError(c);
  c.fleet = std::string(64, 'f');
  EXPECT_NE(validateError(c).find("must be 1..63 characters"), std::string::npos);
  c.fleet = "ok";
  c.fleet_lease_s = 0.01;
  EXPECT_NE(validateError(c).find("fleet_lease_s"), std::string::npos) << validateError(c);
  c.fleet_lease_s = 0.5;
  c.ownership_strength = 5;
  EXPECT_NE(validateError(c).find("ownership_strength = 5 cannot be set with fleet = 'ok'"),
            std::string::npos)
      << validateError(c);
  c.ownership_strength = -1;
  c.node_name = std::string(32, 'n');
  EXPECT_NE(validateError(c).find("node_name = '"), std::string::npos) << validateError(c);
  c.node_name = "n1";
  c.outputs.native_costmap = false;
  c.ros2_namespaces = {"robot1"};
  EXPECT_NE(validateError(c).find("native_costmap"), std::string::npos) << validateError(c);
  c.outputs.native_costmap = true;
  EXPECT_EQ(validateError(c), "");
  c.fleet.clear();  // no fleet: a long name and any strength are fine
  c.node_name = std::string(40, 'n');
  c.ownership_strength = 5;
  EXPECT_EQ(validateError(c), "");
}

}  // namespace
}  // namespace sngnn2d::component
