#include "sngnn2d/sim/astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>
#include <string>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::sim {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

double octile(int di, int dj) {
  const int a = std::abs(di);
  const int b = std::abs(dj);
  return (kSqrt2 - 1.0) * std::min(a, b) + std::max(a, b);
}

bool inside(const adapters::GridF& g, int i, int j) {
  return i >= 0 && j >= 0 && i < g.cols() && j < g.rows();
}

bool passable(const adapters::GridF& g, int i, int j) {
  return inside(g, i, j) && std::isfinite(g(j, i));
}

void checkValue(float v, int i, int j) {
  if (std::isnan(v) || v < 0.0F) {  // the field's name is only built for the message
    check::that(false, "astar", "traversal(" + std::to_string(j) + ", " + std::to_string(i) + ")",
                v, "must be >= 0 or +inf");
  }
}

}  // namespace

void StepCostMapping::validate() const {
  constexpr const char* kWhere = "StepCostMapping::validate";
  switch (kind) {
    case Kind::Linear:
      return;
    case Kind::Power:
      check::that(std::isfinite(parameter) && parameter > 0.0 && parameter <= 20.0, kWhere, "power",
                  parameter, "must be finite and in (0, 20]");
      return;
    case Kind::Floor:
      check::that(std::isfinite(parameter) && parameter >= 0.0 && parameter < 1.0, kWhere, "floor",
                  parameter, "must be finite and in [0, 1)");
      return;
    case Kind::Exponential:
      check::that(std::isfinite(parameter) && parameter > 0.0 && parameter <= 50.0, kWhere,
                  "exponential_k", parameter, "must be finite and in (0, 50]");
      return;
  }
  check::that(false, kWhere, "kind", static_cast<int>(kind), "is not a known mapping");
}

double StepCostMapping::apply(double c) const {
  if (std::isinf(c) && c > 0.0) return c;
  if (kind == Kind::Linear) return c;
  const double x = std::clamp(c, 0.0, 1.0);
  switch (kind) {
    case Kind::Power:
      return std::pow(x, parameter);
    case Kind::Floor:
      return x < parameter ? 0.0 : (x - parameter) / (1.0 - parameter);
    case Kind::Exponential:
      return std::expm1(parameter * x) / std::expm1(parameter);
    case Kind::Linear:
      break;
  }
  return x;
}

std::string StepCostMapping::text() const {
  if (kind == Kind::Linear) return "linear";
  std::ostringstream s;
  s << (kind == Kind::Power ? "power:" : kind == Kind::Floor ? "floor:" : "exp:") << parameter;
  return s.str();
}

StepCostMapping StepCostMapping::parse(const std::string& text) {
  StepCostMapping m;
  if (text == "linear") return m;
  const std::size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (colon == std::string::npos || colon + 1 >= text.size() ||
      (kind != "power" && kind != "floor" && kind != "exp")) {
    throw ConfigError("StepCostMapping::parse: '" + text +
                      "' is not linear, power:P, floor:F or exp:K");
  }
  const std::string value = text.substr(colon + 1);
  std::size_t used = 0;
  double parameter = 0.0;
  try {
    parameter = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size()) {
    throw ConfigError("StepCostMapping::parse: '" + text + "': '" + value + "' is not a number");
  }
  m.kind = kind == "power" ? Kind::Power : kind == "floor" ? Kind::Floor : Kind::Exponential;
  m.parameter = parameter;
  m.validate();
  return m;
}

std::optional<GridPath> astar(const adapters::GridF& traversal, const Eigen::Vector2i& start,
                              const Eigen::Vector2i& goal, const AStarOptions& options) {
  check::nonNegative(options.social_weight, "astar", "options.social_weight");
  check::positive(options.resolution, "astar", "options.resolution");
  if (!passable(traversal, start.x(), start.y()) || !passable(traversal, goal.x(), goal.y())) {
    return std::nullopt;
  }
  checkValue(traversal(start.y(), start.x()), start.x(), start.y());
  checkValue(traversal(goal.y(), goal.x()), goal.x(), goal.y());
  const int w = static_cast<int>(traversal.cols());
  const int h = static_cast<int>(traversal.rows());
  const auto index = [w](int i, int j) { return static_cast<std::size_t>(j) * w + i; };
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);

  struct Node {
    double f;
    double g;
    std::int32_t idx;
    bool operator>(const Node& o) const { return f > o.f || (f == o.f && g < o.g); }
  };
  std::priority_queue<Node, std::vector<Node>, std::greater<>> open;
  const std::size_t s = index(start.x(), start.y());
  const std::size_t t = index(goal.x(), goal.y());
  g[s] = 0.0;
  open.push(
      {octile(goal.x() - start.x(), goal.y() - start.y()), 0.0, static_cast<std::int32_t>(s)});
  static constexpr int kDi[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDj[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const double wgt = options.social_weight;

  while (!open.empty()) {
    const Node node = open.top();
    open.pop();
    const auto u = static_cast<std::size_t>(node.idx);
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == t) break;
    const int ui = static_cast<int>(u % w);
    const int uj = static_cast<int>(u / w);
    const double cu = traversal(uj, ui);
    for (int k = 0; k < 8; ++k) {
      const int vi = ui + kDi[k];
      const int vj = uj + kDj[k];
      if (!passable(traversal, vi, vj)) continue;
      const bool diagonal = kDi[k] != 0 && kDj[k] != 0;
      if (diagonal &&
          (!passable(traversal, ui + kDi[k], uj) || !passable(traversal, ui, uj + kDj[k]))) {
        continue;
      }
      const std::size_t v = index(vi, vj);
      if (closed[v]) continue;
      const float cv = traversal(vj, vi);
      checkValue(cv, vi, vj);
      const double step = (diagonal ? kSqrt2 : 1.0) * (1.0 + wgt * 0.5 * (cu + cv));
      const double ng = g[u] + step;
      if (ng < g[v]) {
        g[v] = ng;
        parent[v] = static_cast<std::int32_t>(u);
        open.push({ng + octile(goal.x() - vi, goal.y() - vj), ng, static_cast<std::int32_t>(v)});
      }
    }
  }
  if (!std::isfinite(g[t])) return std::nullopt;
  GridPath path;
  path.cost = g[t] * options.resolution;
  for (std::int64_t v = static_cast<std::int64_t>(t); v >= 0;
       v = parent[static_cast<std::size_t>(v)]) {
    path.cells.emplace_back(static_cast<int>(v % w), static_cast<int>(v / w));
    if (static_cast<std::size_t>(v) == s) break;
  }
  std::reverse(path.cells.begin(), path.cells.end());
  return path;
}

std::optional<Eigen::Vector2i> nearestPassableCell(const adapters::GridF& traversal,
                                                   const Eigen::Vector2i& cell,
                                                   int max_radius_cells) {
  if (passable(traversal, cell.x(), cell.y())) return cell;
  std::optional<Eigen::Vector2i> best;
  int best_d2 = std::numeric_limits<int>::max();
  for (int dj = -max_radius_cells; dj <= max_radius_cells; ++dj) {
    for (int di = -max_radius_cells; di <= max_radius_cells; ++di) {
      const int d2 = di * di + dj * dj;
      if (d2 > max_radius_cells * max_radius_cells || d2 >= best_d2) continue;
      if (passable(traversal, cell.x() + di, cell.y() + dj)) {
        best_d2 = d2;
        best = Eigen::Vector2i(cell.x() + di, cell.y() + dj);
      }
    }
  }
  return best;
}

}  // namespace sngnn2d::sim
