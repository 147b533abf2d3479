// A* on 8-connected grids (astar.hpp): known optimal answers, lethal cells, no path, and
// agreement with an independent Dijkstra on random grids.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/astar.hpp"

namespace sim = sngnn2d::sim;
using GridF = sngnn2d::adapters::GridF;
using Cell = Eigen::Vector2i;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const double kSqrt2 = std::sqrt(2.0);

// Reference: plain Dijkstra with the same step rule, written independently of astar.cpp.
double dijkstra(const GridF& g, Cell s, Cell t, double w) {
  const int W = static_cast<int>(g.cols()), H = static_cast<int>(g.rows());
  auto ok = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < W && j < H && std::isfinite(g(j, i));
  };
  if (!ok(s.x(), s.y()) || !ok(t.x(), t.y())) return -1.0;
  std::vector<double> dist(static_cast<std::size_t>(W * H), INFINITY);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[s.y() * W + s.x()] = 0;
  q.push({0.0, s.y() * W + s.x()});
  while (!q.empty()) {
    auto [d, u] = q.top();
    q.pop();
    if (d > dist[u]) continue;
    const int ui = u % W, uj = u / W;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const int vi = ui + di, vj = uj + dj;
        if (!ok(vi, vj)) continue;
        if (di != 0 && dj != 0 && (!ok(ui + di, uj) || !ok(ui, uj + dj))) continue;
        const double len = (di != 0 && dj != 0) ? kSqrt2 : 1.0;
        const double nd = d + len * (1.0 + w * 0.5 * (g(uj, ui) + g(vj, vi)));
        if (nd < dist[vj * W + vi] - 1e-12) {
          dist[vj * W + vi] = nd;
          q.push({nd, vj * W + vi});
        }
      }
    }
  }
  const double r = dist[t.y() * W + t.x()];
  return std::isfinite(r) ? r : -1.0;
}

// Cost of a returned path recomputed from its cells (also checks adjacency).
double pathCost(const GridF& g, const sim::GridPath& p, double w) {
  double c = 0.0;
  for (std::size_t k = 1; k < p.cells.size(); ++k) {
    const Cell a = p.cells[k - 1], b = p.cells[k];
    const Cell d = b - a;
    EXPECT_LE(std::abs(d.x()), 1);
    EXPECT_LE(std::abs(d.y()), 1);
    const double len = (d.x() != 0 && d.y() != 0) ? kSqrt2 : 1.0;
    c += len * (1.0 + w * 0.5 * (g(a.y(), a.x()) + g(b.y(), b.x())));
  }
  return c;
}

}  // namespace

TEST(AStar, DiagonalOfAFreeSquare) {
  const GridF g = GridF::Zero(5, 5);
  const auto p = sim::astar(g, {0, 0}, {4, 4});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->cells.size(), 5u);
  EXPECT_NEAR(p->cost, 4 * kSqrt2, 1e-9);
  EXPECT_EQ(p->cells.front(), Cell(0, 0));
  EXPECT_EQ(p->cells.back(), Cell(4, 4));
}

TEST(AStar, KnightMoveAndResolutionScale) {
  const GridF g = GridF::Zero(4, 6);
  const auto p = sim::astar(g, {0, 0}, {5, 2}, {0.0, 0.1});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->cost, 0.1 * (2 * kSqrt2 + 3), 1e-12);  // octile distance, in metres
}

TEST(AStar, StartEqualsGoal) {
  const GridF g = GridF::Zero(3, 3);
  const auto p = sim::astar(g, {1, 1}, {1, 1});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->cells.size(), 1u);
  EXPECT_EQ(p->cost, 0.0);
}

TEST(AStar, ThroughTheOnlyGapOfAWall) {
  // 7 wide, 5 high; column i = 3 lethal except its top cell (3, 4).
  GridF g = GridF::Zero(5, 7);
  for (int j = 0; j < 4; ++j) g(j, 3) = kInf;
  const auto p = sim::astar(g, {0, 0}, {6, 0});
  ASSERT_TRUE(p);
  // (0,0) -> (2,4): 2 diagonals + 2 sides; (2,4) -> (4,4): 2 sides (no corner cutting past the
  // wall's top); (4,4) -> (6,0): 2 diagonals + 2 sides.
  EXPECT_NEAR(p->cost, 4 * kSqrt2 + 6, 1e-9);
  bool through_gap = false;
  for (const Cell& c : p->cells) {
    EXPECT_TRUE(std::isfinite(g(c.y(), c.x()))) << c.transpose();
    through_gap = through_gap || c == Cell(3, 4);
  }
  EXPECT_TRUE(through_gap);
}

TEST(AStar, RefusesLethalStartOrGoal) {
  GridF g = GridF::Zero(4, 4);
  g(0, 0) = kInf;
  EXPECT_FALSE(sim::astar(g, {0, 0}, {3, 3}));
  EXPECT_FALSE(sim::astar(g, {3, 3}, {0, 0}));
  EXPECT_FALSE(sim::astar(g, {-1, 0}, {3, 3}));  // outside
  EXPECT_FALSE(sim::astar(g, {0, 1}, {4, 3}));
}

TEST(AStar, ReportsNoPathWhenTheGoalIsWalledIn) {
  GridF g = GridF::Zero(6, 6);
  for (int k = 2; k <= 4; ++k) {
    g(2, k) = g(4, k) = kInf;
    g(k, 2) = g(k, 4) = kInf;
  }
  EXPECT_FALSE(sim::astar(g, {0, 0}, {3, 3}));
}

TEST(AStar, NeverSqueezesBetweenCornerTouchingLethalCells) {
  GridF g = GridF::Zero(2, 2);
  g(0, 1) = kInf;  // cell (1, 0)
  g(1, 0) = kInf;  // cell (0, 1)
  EXPECT_FALSE(sim::astar(g, {0, 0}, {1, 1}));
}

TEST(AStar, SocialCostMakesADetourWorthIt) {
  // A costly band across the middle row, free only at its right end.
  GridF g = GridF::Zero(5, 9);
  for (int i = 0; i < 8; ++i) g(2, i) = 1.0F;
  const auto cheap = sim::astar(g, {0, 0}, {0, 4}, {0.0, 1.0});
  ASSERT_TRUE(cheap);
  EXPECT_NEAR(cheap->cost, 4.0, 1e-9);  // straight up, cost ignored
  const auto social = sim::astar(g, {0, 0}, {0, 4}, {20.0, 1.0});
  ASSERT_TRUE(social);
  bool crossed_at_gap = false;
  for (const Cell& c : social->cells) crossed_at_gap = crossed_at_gap || c == Cell(8, 2);
  EXPECT_TRUE(crossed_at_gap);
  EXPECT_NEAR(social->cost, dijkstra(g, {0, 0}, {0, 4}, 20.0), 1e-9);
}

TEST(AStar, MatchesDijkstraOnRandomGrids) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0F, 1.0F);
  int compared = 0, no_path = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 3 + trial % 9, h = 3 + (trial / 9) % 7;
    GridF g(h, w);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) g(j, i) = u(rng) < 0.25F ? kInf : u(rng);
    }
    const Cell s(static_cast<int>(u(rng) * w) % w, static_cast<int>(u(rng) * h) % h);
    const Cell t(static_cast<int>(u(rng) * w) % w, static_cast<int>(u(rng) * h) % h);
    const double weight = (trial % 3) * 2.5;
    const double ref = dijkstra(g, s, t, weight);
    const auto p = sim::astar(g, s, t, {weight, 1.0});
    if (ref < 0) {
      EXPECT_FALSE(p) << "trial " << trial;
      ++no_path;
      continue;
    }
    ASSERT_TRUE(p) << "trial " << trial;
    EXPECT_NEAR(p->cost, ref, 1e-6) << "trial " << trial;
    EXPECT_NEAR(pathCost(g, *p, weight), ref, 1e-6) << "trial " << trial;
    for (const Cell& c : p->cells) EXPECT_TRUE(std::isfinite(g(c.y(), c.x())));
    ++compared;
  }
  EXPECT_GT(compared, 60);
  EXPECT_GT(no_path, 5);
}

TEST(AStar, RejectsBadOptionsAndValues) {
  GridF g = GridF::Zero(3, 3);
  EXPECT_THROW(sim::astar(g, {0, 0}, {2, 2}, {-1.0, 1.0}), sngnn2d::ConfigError);
  EXPECT_THROW(sim::astar(g, {0, 0}, {2, 2}, {0.0, 0.0}), sngnn2d::ConfigError);
  g(1, 1) = -0.5F;
  g(0, 1) = g(1, 0) = -0.5F;
  EXPECT_THROW(sim::astar(g, {0, 0}, {2, 2}), sngnn2d::ConfigError);
}

TEST(AStar, NearestPassableCell) {
  GridF g = GridF::Constant(5, 5, kInf);
  g(4, 1) = 0.0F;
  EXPECT_EQ(*sim::nearestPassableCell(g, {1, 2}, 3), Cell(1, 4));
  EXPECT_FALSE(sim::nearestPassableCell(g, {1, 2}, 1));
}

TEST(StepCostMapping, Definitions) {
  using Kind = sim::StepCostMapping::Kind;
  const sim::StepCostMapping linear;
  EXPECT_EQ(linear.apply(0.37), 0.37);
  const auto power = sim::StepCostMapping::parse("power:2");
  EXPECT_EQ(power.kind, Kind::Power);
  EXPECT_DOUBLE_EQ(power.apply(0.5), 0.25);
  EXPECT_EQ(power.apply(1.0), 1.0);
  const auto floor = sim::StepCostMapping::parse("floor:0.2");
  EXPECT_EQ(floor.apply(0.1), 0.0);
  EXPECT_EQ(floor.apply(0.19), 0.0);
  EXPECT_DOUBLE_EQ(floor.apply(0.6), 0.5);
  EXPECT_DOUBLE_EQ(floor.apply(1.0), 1.0);
  const auto expo = sim::StepCostMapping::parse("exp:3");
  EXPECT_EQ(expo.kind, Kind::Exponential);
  EXPECT_EQ(expo.apply(0.0), 0.0);
  EXPECT_DOUBLE_EQ(expo.apply(1.0), 1.0);
  EXPECT_NEAR(expo.apply(0.5), (std::exp(1.5) - 1.0) / (std::exp(3.0) - 1.0), 1e-15);
  // The adapters' form of the same curve (adapters/costmap.hpp).
  const double k = 3.0, t = 0.3;
  EXPECT_NEAR(expo.apply(t), (std::exp(-k * (1 - t)) - std::exp(-k)) / (1 - std::exp(-k)), 1e-15);
  for (const auto* m : {&linear, &power, &floor, &expo}) {
    EXPECT_TRUE(std::isinf(m->apply(std::numeric_limits<double>::infinity())));  // lethal stays
    EXPECT_EQ(sim::StepCostMapping::parse(m->text()).apply(0.42), m->apply(0.42));
  }
  EXPECT_EQ(power.text(), "power:2");
  EXPECT_EQ(floor.text(), "floor:0.2");
  EXPECT_EQ(expo.text(), "exp:3");
}

TEST(StepCostMapping, RefusesBadParameters) {
  for (const char* bad : {"power:0", "power:-1", "power:nan", "floor:1", "floor:-0.1", "exp:0",
                          "exp:51", "exp:", "cubic:2", "power:2x", "", "linear:1"}) {
    try {
      (void)sim::StepCostMapping::parse(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const sngnn2d::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("StepCostMapping"), std::string::npos) << what;
    }
  }
  sim::StepCostMapping m;
  m.kind = sim::StepCostMapping::Kind::Floor;
  m.parameter = 1.5;
  try {
    m.validate();
    ADD_FAILURE() << "floor 1.5 accepted";
  } catch (const sngnn2d::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("floor"), std::string::npos) << what;
    EXPECT_NE(what.find("1.5"), std::string::npos) << what;
  }
}
