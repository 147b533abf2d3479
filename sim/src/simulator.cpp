#include "sngnn2d/sim/simulator.hpp"

#include <algorithm>
#include <cmath>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/planner.hpp"

namespace sngnn2d::sim {

void SimOptions::validate() const {
  constexpr const char* kWhere = "SimOptions::validate";
  check::that(std::isfinite(dt_s) && dt_s > 0.0 && dt_s <= 0.05, kWhere, "dt_s", dt_s,
              "must be in (0, 0.05]");
  social_force.validate();
  robot.validate();
  world.validate();
  check::positive(walker_goal_tolerance_m, kWhere, "walker_goal_tolerance_m");
  check::positive(walker_stall_s, kWhere, "walker_stall_s");
  check::positive(walker_lookahead_m, kWhere, "walker_lookahead_m");
  check::positive(walker_planner_resolution_m, kWhere, "walker_planner_resolution_m");
}

struct Simulator::WalkerState {
  explicit WalkerState(std::uint64_t seed) : rng(seed) {}
  Rng rng;
  std::vector<Point2> path;
  std::size_t progress = 0;  ///< index of the path point nearest the walker, non-decreasing
  double best_goal_distance = 0.0;
  double last_progress_time = 0.0;
};

Simulator::Simulator(const World& world, const SimOptions& options)
    : world_(world), options_(options), humans_(world.humans) {
  options_.validate();
  robot_.position = world.robot_start;
  robot_.yaw = world.robot_start_yaw;
  walls_ = world.walls();
  obstacle_edges_ = walls_;
  for (const SimObject& o : world.objects) {
    for (const Segment& s : polygonEdges(o.footprint())) obstacle_edges_.push_back(s);
  }
  human_contact_.assign(humans_.size(), false);
  walker_geometry_ = plannerGeometry(world.room, options_.walker_planner_resolution_m);
  walker_traversal_ = staticTraversal(world.room, world.objects, walker_geometry_,
                                      options_.social_force.body_radius_m + 0.1);
  std::uint64_t stream = 1;
  for (std::size_t k = 0; k < humans_.size(); ++k) {
    if (!humans_[k].walking) continue;
    walker_index_.push_back(k);
    walkers_.emplace_back(streamSeed(world.seed, stream++));
    planWalker(walkers_.size() - 1);
  }
}

Simulator::~Simulator() = default;

void Simulator::planWalker(std::size_t k) {
  SimHuman& h = humans_[walker_index_[k]];
  WalkerState& w = walkers_[k];
  const auto path = planPath(walker_traversal_, walker_geometry_, h.position, h.goal,
                             AStarOptions{0.0, options_.walker_planner_resolution_m}, 1.0);
  w.path = path ? *path : std::vector<Point2>{h.position, h.goal};
  w.progress = 0;
  w.best_goal_distance = (h.goal - h.position).norm();
  w.last_progress_time = time_;
}

bool Simulator::drawWalkerGoal(std::size_t k) {
  SimHuman& h = humans_[walker_index_[k]];
  WalkerState& w = walkers_[k];
  const WorldOptions& wo = options_.world;
  Point2 lo = world_.room.front(), hi = world_.room.front();
  for (const Point2& p : world_.room) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (int t = 0; t < 200; ++t) {
    const Point2 g(w.rng.uniform(lo.x(), hi.x()), w.rng.uniform(lo.y(), hi.y()));
    if (!pointInPolygon(g, world_.room) ||
        distanceToSegments(g, walls_) < wo.walker_wall_clearance_m)
      continue;
    if ((g - h.position).norm() < wo.walker_goal_min_distance_m) continue;
    const auto cell = walker_geometry_.cellAt(g.x(), g.y());
    if (!cell || !std::isfinite(walker_traversal_((*cell).y(), (*cell).x()))) continue;
    h.goal = g;
    planWalker(k);
    return true;
  }
  return false;
}

void Simulator::step(const VelocityCommand& command) {
  const double dt = options_.dt_s;
  const SocialForceParams& sf = options_.social_force;
  // 1. Walking humans; the forces use the snapshot `agents` of the start of the step.
  std::vector<Agent> agents;
  agents.reserve(humans_.size() + 1);
  for (const SimHuman& h : humans_) agents.push_back({h.position, h.velocity});
  const Agent robot_agent{robot_.position, robot_.v * headingVector(robot_.yaw),
                          options_.robot.radius_m};
  for (std::size_t k = 0; k < walkers_.size(); ++k) {
    const std::size_t hi = walker_index_[k];
    WalkerState& w = walkers_[k];
    SimHuman& h = humans_[hi];
    const double dg = (h.goal - h.position).norm();
    if (dg < w.best_goal_distance - 0.3) {
      w.best_goal_distance = dg;
      w.last_progress_time = time_;
    }
    if (dg < options_.walker_goal_tolerance_m ||
        time_ - w.last_progress_time > options_.walker_stall_s) {
      drawWalkerGoal(k);
      w.best_goal_distance = (h.goal - h.position).norm();
      w.last_progress_time = time_;
    }
    // Steering target: the path point walker_lookahead_m ahead of the nearest one.
    std::size_t nearest = w.progress;
    double best = (w.path[nearest] - h.position).squaredNorm();
    for (std::size_t j = w.progress; j < w.path.size() && j < w.progress + 40; ++j) {
      const double d = (w.path[j] - h.position).squaredNorm();
      if (d < best) {
        best = d;
        nearest = j;
      }
    }
    w.progress = nearest;
    std::size_t target = nearest;
    while (target + 1 < w.path.size() &&
           (w.path[target] - h.position).norm() < options_.walker_lookahead_m) {
      ++target;
    }
    Walker walker{h.position, h.velocity, w.path[target], h.desired_speed};
    std::vector<Agent> others;
    others.reserve(agents.size());
    for (std::size_t j = 0; j < agents.size(); ++j) {
      if (j != hi) others.push_back(agents[j]);
    }
    others.push_back(robot_agent);
    const Point2 f = socialForce(walker, others, obstacle_edges_, sf);
    integrateWalker(walker, f, walls_, world_.room, sf, dt);
    h.position = walker.position;
    h.velocity = walker.velocity;
    if (h.velocity.norm() > 0.1) h.yaw = std::atan2(h.velocity.y(), h.velocity.x());
  }

  // 2. The robot; steps into walls or objects are refused.
  const RobotLimits& lim = options_.robot;
  RobotState moved = stepRobot(robot_, command, lim, dt);
  auto clearance = [&](const Point2& p) {
    if (!pointInPolygon(p, world_.room)) return 0.0;
    double c = distanceToSegments(p, walls_);
    for (const SimObject& o : world_.objects)
      c = std::min(c, distanceToPolygonArea(p, o.footprint()));
    return c;
  };
  const bool blocked = clearance(moved.position) < lim.radius_m;
  if (blocked) {
    moved.position = robot_.position;
    moved.v = 0.0;
  }
  // In contact while blocked or within one full-speed step of touching (a robot pushing on a
  // wall creeps up to it in small accepted steps; that is still the same contact).
  const bool contact =
      blocked || clearance(moved.position) < lim.radius_m + lim.max_speed_mps * dt + 1e-9;
  if (contact && !obstacle_contact_) ++collisions_.obstacles;
  obstacle_contact_ = contact;
  robot_ = moved;

  // 3. Robot-human contacts.
  for (std::size_t k = 0; k < humans_.size(); ++k) {
    const bool contact = (humans_[k].position - robot_.position).norm() <
                         lim.radius_m + options_.world.human_radius_m;
    if (contact && !human_contact_[k]) {
      ++collisions_.humans;
      if (humans_[k].walking) ++collisions_.walking_humans;
    }
    human_contact_[k] = contact;
  }
  ++steps_;
  time_ = static_cast<double>(steps_) * dt;
}

Scene Simulator::scene() const {
  return sceneInRobotFrame(world_.room, humans_, world_.objects, world_.interactions,
                           robot_.position, robot_.yaw);
}

std::vector<Segment> Simulator::interactionSegments() const {
  return sim::interactionSegments(humans_, world_.objects, world_.interactions);
}

}  // namespace sngnn2d::sim
