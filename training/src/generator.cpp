// The SocNav1-style scenario generator. The strategy and the frames are described at the top of
// generator.hpp; this file follows it step by step. Everything up to the final conversion works in
// SocNav1's screen frame (x right, y down, orientation clockwise from screen-up), in metres and
// radians.
#include "sngnn2d/training/generator.hpp"

#include <algorithm>
#include <array>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/base/geometry.hpp"
#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::training {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;  // clockwise (Boost's sense), closed
using BMulti = bg::model::multi_polygon<BPolygon>;
using BBox = bg::model::box<BPoint>;

constexpr double kPi = std::numbers::pi;

// The RNG (Rng, splitmix64) and wrapAngle are base's: the streams they give are the generator's
// contract (scene k of seed S is the same on every machine and in every version).

/// Unit vector of heading `a` in the screen frame: a = 0 is screen-up (0, -1), clockwise on screen.
BPoint heading(double a) {
  return {std::sin(a), -std::cos(a)};
}

/// Rectangle centred at (cx, cy) with half-extent hw along the entity's lateral axis (screen x when
/// a = 0) and hd along its heading, turned by orientation a.
BPolygon orientedRect(double cx, double cy, double a, double hw, double hd) {
  const double ux = std::cos(a), uy = std::sin(a);  // lateral axis
  const BPoint h = heading(a);
  BPolygon p;
  auto corner = [&](double su, double sh) {
    return BPoint(cx + su * hw * ux + sh * hd * h.x(), cy + su * hw * uy + sh * hd * h.y());
  };
  p.outer() = {corner(-1, -1), corner(-1, 1), corner(1, 1), corner(1, -1), corner(-1, -1)};
  bg::correct(p);
  return p;
}

/// Removes consecutive vertices closer than 1 mm and vertices on a straight line through their
/// neighbours (Boolean operations on rectangles leave both where edges are collinear).
void removeRedundantVertices(BPolygon& poly) {
  auto& ring = poly.outer();
  std::vector<BPoint> pts(ring.begin(), ring.end());
  if (!pts.empty() && bg::distance(pts.front(), pts.back()) < 1e-9) pts.pop_back();  // open it
  bool changed = true;
  while (changed && pts.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < pts.size() && pts.size() >= 3; ++i) {
      const BPoint& prev = pts[(i + pts.size() - 1) % pts.size()];
      const BPoint& cur = pts[i];
      const BPoint& next = pts[(i + 1) % pts.size()];
      const double ax = cur.x() - prev.x(), ay = cur.y() - prev.y();
      const double bx = next.x() - cur.x(), by = next.y() - cur.y();
      const double la = std::hypot(ax, ay), lb = std::hypot(bx, by);
      const bool duplicate = la < 1e-3;
      const bool collinear = !duplicate && lb >= 1e-3 &&
                             std::abs(ax * by - ay * bx) < 1e-9 * la * lb &&
                             ax * bx + ay * by > 0.0;
      if (duplicate || collinear) {
        pts.erase(pts.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  ring.assign(pts.begin(), pts.end());
  if (!pts.empty()) ring.push_back(pts.front());
}

/// Whether a room polygon passes every degeneracy check.
bool acceptableRoom(const BPolygon& poly, const GeneratorOptions& opt) {
  const auto& ring = poly.outer();
  if (ring.size() < 4 || !poly.inners().empty()) return false;  // closed: >= 3 distinct + closing
  if (!bg::is_valid(poly)) return false;                        // simple, no spikes, closed
  if (bg::area(poly) < opt.min_room_area_m2) return false;
  const std::size_t n = ring.size() - 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (bg::distance(ring[i], ring[i + 1]) < opt.min_wall_edge_m) return false;
    for (std::size_t j = i + 1; j < n; ++j) {  // no vertex visited twice (SocNav1's own check)
      if (bg::distance(ring[i], ring[j]) < 1e-6) return false;
    }
  }
  return true;
}

struct DrawnRoom {
  BPolygon polygon;  // screen frame, placed around the robot
  bool subtracted = false;
  bool united = false;
};

/// One try of step 1 before placement: (p1 [- p2]) [+ p3], or std::nullopt when degenerate.
std::optional<DrawnRoom> composeRoom(Rng& rng, const GeneratorOptions& opt) {
  std::array<BPolygon, 3> rects;
  for (auto& r : rects) {
    const double hw = std::min(10.0, std::abs(rng.normal(1.5, 2.5)) + 1.5) / 2.0;
    const double hh = std::min(10.0, std::abs(rng.normal(3.0, 2.5)) + 4.0) / 2.0;
    const double cx = rng.uniform(-opt.rect_offset_m, opt.rect_offset_m);
    const double cy = rng.uniform(-opt.rect_offset_m, opt.rect_offset_m);
    r = orientedRect(cx, cy, 0.0, hw, hh);  // a = 0: lateral = screen x, heading = screen y
  }
  DrawnRoom room;
  room.subtracted = rng.bernoulli(opt.subtract_probability);
  room.united = rng.bernoulli(opt.unite_probability);
  if (opt.reject_plain_rectangles && !room.subtracted && !room.united) return std::nullopt;

  BMulti current;
  current.push_back(rects[0]);
  if (room.subtracted) {
    BMulti out;
    bg::difference(current, rects[1], out);
    current = std::move(out);
  }
  if (room.united) {
    BMulti out;
    bg::union_(current, rects[2], out);
    current = std::move(out);
  }
  if (current.size() != 1 || !current.front().inners().empty()) return std::nullopt;
  room.polygon = std::move(current.front());
  removeRedundantVertices(room.polygon);
  bg::correct(room.polygon);
  if (!acceptableRoom(room.polygon, opt)) return std::nullopt;
  return room;
}

BPolygon robotSquare(const GeneratorOptions& opt) {
  return orientedRect(0.0, 0.0, 0.0, opt.robot_half_size_m, opt.robot_half_size_m);
}

/// Step 1 after composition: rotate about the bounding-box centre, then put that centre at a normal
/// offset from the robot until the robot's square lies within the room. False when no offset works.
bool placeRoom(Rng& rng, const GeneratorOptions& opt, BPolygon& poly) {
  const double theta = opt.rotate_room ? rng.uniform(0.0, 2.0 * kPi) : 0.0;
  BBox box = bg::return_envelope<BBox>(poly);
  const double cx = 0.5 * (box.min_corner().x() + box.max_corner().x());
  const double cy = 0.5 * (box.min_corner().y() + box.max_corner().y());
  const double c = std::cos(theta), s = std::sin(theta);
  for (auto& p : poly.outer()) {
    const double x = p.x() - cx, y = p.y() - cy;
    p = BPoint(c * x - s * y, s * x + c * y);
  }
  box = bg::return_envelope<BBox>(poly);
  const double rx = 0.5 * (box.min_corner().x() + box.max_corner().x());
  const double ry = 0.5 * (box.min_corner().y() + box.max_corner().y());
  const BPolygon robot = robotSquare(opt);
  for (int attempt = 0; attempt < opt.max_room_placement_attempts; ++attempt) {
    const double ox = rng.normal(0.0, opt.room_offset_sd_m);
    const double oy = rng.normal(0.0, opt.room_offset_sd_m);
    BPolygon moved = poly;
    for (auto& p : moved.outer()) p = BPoint(p.x() - rx + ox, p.y() - ry + oy);
    if (bg::within(robot, moved)) {
      poly = std::move(moved);
      return true;
    }
  }
  return false;
}

/// Step 1: a room around the robot. Counts every room drawn in `info.rooms_drawn`.
DrawnRoom drawRoom(Rng& rng, const GeneratorOptions& opt, GenerationInfo& info) {
  for (int attempt = 0; attempt < opt.max_room_attempts; ++attempt) {
    ++info.rooms_drawn;
    std::optional<DrawnRoom> room = composeRoom(rng, opt);
    if (room && placeRoom(rng, opt, room->polygon) && acceptableRoom(room->polygon, opt)) {
      return std::move(*room);
    }
  }
  throw std::runtime_error("generateScene: no acceptable room in max_room_attempts = " +
                           std::to_string(opt.max_room_attempts) + " tries");
}

/// Step 2's count: int(|N(1, 4)|) mod 15, and a uniform pick of 0, 1 or 2 when that is 0.
int drawHumanCount(Rng& rng) {
  int n = static_cast<int>(std::abs(rng.normal(1.0, 4.0))) % 15;
  if (n == 0) n = rng.uniformInt(3);
  return n;
}

struct Entity {
  EntityId id = 0;
  bool human = true;
  double x = 0.0, y = 0.0, a = 0.0;  // screen frame [m], orientation [rad] clockwise from up
};

class Layout {
 public:
  Layout(const GeneratorOptions& opt, const BPolygon& room) : opt_(opt), room_(room) {}

  /// Whether an entity of this kind fits at (x, y, a): footprint within the room, spacing to every
  /// entity placed so far, clearance to the robot.
  bool fits(bool human, double x, double y, double a) const {
    const double rx = std::max(0.0, std::abs(x) - opt_.robot_half_size_m);
    const double ry = std::max(0.0, std::abs(y) - opt_.robot_half_size_m);
    if (std::hypot(rx, ry) < opt_.min_robot_clearance_m) return false;
    for (const Entity& e : entities_) {
      if (std::hypot(e.x - x, e.y - y) < opt_.min_entity_spacing_m) return false;
    }
    const BPolygon footprint =
        human ? orientedRect(x, y, a, opt_.human_width_m / 2, opt_.human_depth_m / 2)
              : orientedRect(x, y, a, opt_.object_size_m / 2, opt_.object_size_m / 2);
    return bg::within(footprint, room_);
  }

  /// Step 2: one human by rejection; false after max_human_attempts tries.
  bool placeHuman(Rng& rng) {
    for (int attempt = 0; attempt < opt_.max_human_attempts; ++attempt) {
      double x = 0.0, y = 0.0;
      if (rng.uniformInt(3) == 0) {
        x = rng.normal(0.0, 1.5);
        y = rng.normal(0.0, 1.5);
      } else {
        x = rng.uniform(-4.0, 4.0);
        y = rng.uniform(-4.0, 4.0);
      }
      const double a = rng.uniform(-kPi, kPi);
      if (fits(true, x, y, a)) {
        entities_.push_back({nextId_++, true, x, y, a});
        return true;
      }
    }
    return false;
  }

  /// Step 3: a partner (human) or an object straight ahead of entity `owner`, facing it, at a
  /// uniform distance in [lo, hi). The owner turns around after half the tries and back if all
  /// fail. Returns whether it was placed.
  bool placeCompanion(Rng& rng, std::size_t owner, bool human, double lo, double hi) {
    const double original = entities_[owner].a;
    for (int attempt = 0; attempt < opt_.max_partner_attempts; ++attempt) {
      if (attempt == opt_.max_partner_attempts / 2 && attempt > 0) {
        entities_[owner].a = wrapAngle(original + kPi);
      }
      const Entity& o = entities_[owner];
      const double d = rng.uniform(lo, hi);
      const BPoint h = heading(o.a);
      const double x = o.x + d * h.x(), y = o.y + d * h.y();
      const double a = wrapAngle(o.a + kPi);
      if (fits(human, x, y, a)) {
        const EntityId owner_id = o.id;
        const EntityId id = nextId_++;
        entities_.push_back({id, human, x, y, a});
        interactions_.push_back({owner_id, id});
        if (human) interactions_.push_back({id, owner_id});  // SocNav1 lists both directions
        return true;
      }
    }
    entities_[owner].a = original;
    return false;
  }

  std::size_t size() const { return entities_.size(); }
  const std::vector<Entity>& entities() const { return entities_; }
  const std::vector<Interaction>& interactions() const { return interactions_; }

 private:
  const GeneratorOptions& opt_;
  const BPolygon& room_;
  std::vector<Entity> entities_;
  std::vector<Interaction> interactions_;
  EntityId nextId_ = 1;
};

/// Step 5 (MotionOptions): the velocities of the people, in the robot frame.
void drawMotion(Rng rng, const MotionOptions& m, Scene& scene) {
  const std::size_t n = scene.humans.size();
  std::map<EntityId, std::size_t> index;
  for (std::size_t i = 0; i < n; ++i) index.emplace(scene.humans[i].id, i);
  std::set<EntityId> objects;
  for (const Object& o : scene.objects) objects.insert(o.id);
  std::vector<std::size_t> group(n);  // union-find, the root is the group's first human
  for (std::size_t i = 0; i < n; ++i) group[i] = i;
  const auto root = [&](std::size_t i) {
    while (group[i] != i) i = group[i] = group[group[i]];
    return i;
  };
  std::vector<bool> busy(n, false);  // interacts with an object
  for (const Interaction& link : scene.interactions) {
    const auto a = index.find(link.a), b = index.find(link.b);
    if (a != index.end() && b != index.end()) {
      const std::size_t ra = root(a->second), rb = root(b->second);
      group[std::max(ra, rb)] = std::min(ra, rb);
    } else if (a != index.end() && objects.count(link.b)) {
      busy[a->second] = true;
    } else if (b != index.end() && objects.count(link.a)) {
      busy[b->second] = true;
    }
  }
  std::vector<bool> group_busy(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (busy[i]) group_busy[root(i)] = true;
  }
  std::vector<Point2> velocity(n, Point2::Zero());
  for (std::size_t g = 0; g < n; ++g) {
    if (root(g) != g) continue;  // groups in the order of their first human
    const bool stands = rng.bernoulli(m.standing_fraction);
    const double speed = rng.uniform(m.speed_min_mps, m.speed_max_mps);
    const double direction = scene.humans[g].yaw + rng.normal(0.0, m.direction_sigma_rad);
    if (stands || group_busy[g]) continue;
    velocity[g] = speed * Point2(std::cos(direction), std::sin(direction));
  }
  for (std::size_t i = 0; i < n; ++i) {
    scene.humans[i].vx = velocity[root(i)].x() + 0.0;
    scene.humans[i].vy = velocity[root(i)].y() + 0.0;
  }
}

}  // namespace

std::uint64_t sceneSeed(std::uint64_t seed, std::uint64_t index) {
  return splitmix64(splitmix64(seed) ^ index);
}

void validateGeneratorOptions(const GeneratorOptions& o) {
  constexpr const char* kWhere = "validateGeneratorOptions";
  check::nonNegative(o.rect_offset_m, kWhere, "rect_offset_m");
  check::nonNegative(o.room_offset_sd_m, kWhere, "room_offset_sd_m");
  check::nonNegative(o.min_room_area_m2, kWhere, "min_room_area_m2");
  check::nonNegative(o.min_wall_edge_m, kWhere, "min_wall_edge_m");
  check::positive(o.robot_half_size_m, kWhere, "robot_half_size_m");
  check::positive(o.human_width_m, kWhere, "human_width_m");
  check::positive(o.human_depth_m, kWhere, "human_depth_m");
  check::positive(o.object_size_m, kWhere, "object_size_m");
  check::nonNegative(o.min_entity_spacing_m, kWhere, "min_entity_spacing_m");
  check::nonNegative(o.min_robot_clearance_m, kWhere, "min_robot_clearance_m");
  check::inRange(o.subtract_probability, 0.0, 1.0, kWhere, "subtract_probability");
  check::inRange(o.unite_probability, 0.0, 1.0, kWhere, "unite_probability");
  check::inRange(o.partner_probability, 0.0, 1.0, kWhere, "partner_probability");
  check::inRange(o.object_probability, 0.0, 1.0, kWhere, "object_probability");
  check::positive(o.partner_min_m, kWhere, "partner_min_m");
  check::positive(o.partner_max_m, kWhere, "partner_max_m");
  check::positive(o.object_min_m, kWhere, "object_min_m");
  check::positive(o.object_max_m, kWhere, "object_max_m");
  check::that(o.partner_max_m >= o.partner_min_m, kWhere, "partner_max_m", o.partner_max_m,
              "must be >= partner_min_m");
  check::that(o.object_max_m >= o.object_min_m, kWhere, "object_max_m", o.object_max_m,
              "must be >= object_min_m");
  check::that(o.max_room_attempts >= 1, kWhere, "max_room_attempts", o.max_room_attempts,
              "must be >= 1");
  check::that(o.max_room_placement_attempts >= 1, kWhere, "max_room_placement_attempts",
              o.max_room_placement_attempts, "must be >= 1");
  check::that(o.max_human_attempts >= 1, kWhere, "max_human_attempts", o.max_human_attempts,
              "must be >= 1");
  check::that(o.max_layout_attempts >= 1, kWhere, "max_layout_attempts", o.max_layout_attempts,
              "must be >= 1");
  check::that(o.max_partner_attempts >= 1, kWhere, "max_partner_attempts", o.max_partner_attempts,
              "must be >= 1");
  const MotionOptions& m = o.motion;
  check::inRange(m.standing_fraction, 0.0, 1.0, kWhere, "motion.standing_fraction");
  check::positive(m.speed_min_mps, kWhere, "motion.speed_min_mps");
  check::positive(m.speed_max_mps, kWhere, "motion.speed_max_mps");
  check::that(m.speed_max_mps >= m.speed_min_mps, kWhere, "motion.speed_max_mps", m.speed_max_mps,
              "must be >= motion.speed_min_mps");
  check::that(m.speed_max_mps <= SceneLimits{}.max_speed_mps, kWhere, "motion.speed_max_mps",
              m.speed_max_mps, "must be <= SceneLimits::max_speed_mps");
  check::nonNegative(m.direction_sigma_rad, kWhere, "motion.direction_sigma_rad");
}

GeneratedScene generateSceneWithInfo(std::uint64_t seed, std::uint64_t index,
                                     const GeneratorOptions& opt) {
  validateGeneratorOptions(opt);
  Rng rng(sceneSeed(seed, index));
  GeneratedScene out;
  GenerationInfo& info = out.info;
  info.drawn_humans = drawHumanCount(rng);

  std::optional<DrawnRoom> room;
  std::optional<Layout> layout;
  for (int attempt = 1; attempt <= opt.max_layout_attempts; ++attempt) {
    const bool last = attempt == opt.max_layout_attempts;
    ++info.layouts_drawn;
    info.primary_humans = 0;
    info.partners_requested = info.partners_placed = 0;
    info.objects_requested = info.objects_placed = 0;
    layout.reset();  // it refers to the room: drop it first
    room = drawRoom(rng, opt, info);
    layout.emplace(opt, room->polygon);
    bool complete = true;
    for (int i = 0; i < info.drawn_humans; ++i) {
      if (!layout->placeHuman(rng)) {
        complete = false;
        if (!last) break;
        continue;  // the last layout keeps the humans that fit
      }
      ++info.primary_humans;
      const std::size_t owner = layout->size() - 1;
      if (rng.bernoulli(opt.partner_probability)) {
        ++info.partners_requested;
        info.partners_placed +=
            layout->placeCompanion(rng, owner, true, opt.partner_min_m, opt.partner_max_m);
      } else if (rng.bernoulli(opt.object_probability)) {
        ++info.objects_requested;
        info.objects_placed +=
            layout->placeCompanion(rng, owner, false, opt.object_min_m, opt.object_max_m);
      }
    }
    if (complete) break;
  }
  info.room_subtracted = room->subtracted;
  info.room_united = room->united;
  info.room_area_m2 = bg::area(room->polygon);

  // Screen frame -> robot frame (socnav1.hpp): x = -y_s, y = -x_s, yaw = -orientation.
  Scene& scene = out.scene;
  scene.identifier = "gen-" + std::to_string(seed) + "-" + std::to_string(index);
  for (const Entity& e : layout->entities()) {
    if (e.human) {
      Human h;
      h.id = e.id;
      h.x = -e.y;
      h.y = -e.x;
      h.yaw = wrapAngle(-e.a);
      scene.humans.push_back(h);
    } else {
      scene.objects.push_back(Object{e.id, -e.y, -e.x, wrapAngle(-e.a)});
    }
  }
  const auto& ring = room->polygon.outer();
  for (std::size_t i = 0; i + 1 < ring.size(); ++i)
    scene.room.emplace_back(-ring[i].y(), -ring[i].x());
  scene.interactions = layout->interactions();
  if (opt.motion.enabled)
    drawMotion(Rng(streamSeed(sceneSeed(seed, index), kMotionStream)), opt.motion, scene);
  validateScene(scene);  // last defence: a failure here is a bug of this file
  return out;
}

Scene generateScene(std::uint64_t seed, std::uint64_t index, const GeneratorOptions& options) {
  return generateSceneWithInfo(seed, index, options).scene;
}

std::vector<Scene> generateScenes(std::uint64_t seed, std::uint64_t start_index, std::size_t count,
                                  const GeneratorOptions& options) {
  validateGeneratorOptions(options);
  std::vector<Scene> scenes;
  scenes.reserve(count);
  for (std::size_t i = 0; i < count; ++i)
    scenes.push_back(generateScene(seed, start_index + i, options));
  return scenes;
}

void writeSceneFile(const std::filesystem::path& path, std::uint64_t seed,
                    std::uint64_t start_index, std::uint64_t count, const GeneratorOptions& options,
                    const SceneFileProgress& progress) {
  if (count > std::numeric_limits<std::uint64_t>::max() - start_index) {
    throw ConfigError("writeSceneFile: start_index " + std::to_string(start_index) + " + count " +
                      std::to_string(count) + " overflows the scene index");
  }
  validateGeneratorOptions(options);
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw FileError("writeSceneFile: cannot open '" + path.string() + "' for writing");
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t index = start_index + i;
    file << toSocNav1(generateScene(seed, index, options)) << '\n';
    if (!file) {
      throw FileError("writeSceneFile: writing '" + path.string() + "' failed at scene " +
                      std::to_string(index));
    }
    if (progress) progress(i + 1, count);
  }
  file.close();
  if (!file) throw FileError("writeSceneFile: closing '" + path.string() + "' failed");
}

}  // namespace sngnn2d::training
