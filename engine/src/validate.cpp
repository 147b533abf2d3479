// Scene validation at the engine boundary (declared and documented in sngnn2d/validate.hpp).
//
// Order of the checks: every size against its limit first (so nothing is iterated or allocated
// from an absurd size), then the elements field by field, then the relations between them (ids,
// interactions), then the room area and the score. The first problem found is reported.
#include "sngnn2d/validate.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <system_error>
#include <vector>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d {
namespace {

using check::num;

/// "humans[2].x": built only when a check fails, so a valid scene costs no string allocations.
struct FieldName {
  const char* array = "";
  std::size_t index = 0;
  const char* member = "";  ///< empty for the element itself ("interactions[4]")

  std::string str() const {
    std::string name = std::string(array) + "[" + std::to_string(index) + "]";
    if (*member != '\0') name += std::string(".") + member;
    return name;
  }
};

std::optional<std::string> checkFinite(const FieldName& field, double value) {
  if (std::isfinite(value)) return std::nullopt;
  return field.str() + " = " + num(value) + " is not finite";
}

std::optional<std::string> checkCoordinate(const FieldName& field, double value,
                                           const SceneLimits& limits) {
  if (auto problem = checkFinite(field, value)) return problem;
  if (std::abs(value) <= limits.max_abs_coordinate_m) return std::nullopt;  // false for NaN limit
  return field.str() + " = " + num(value) +
         " is beyond max_abs_coordinate_m = " + num(limits.max_abs_coordinate_m);
}

std::optional<std::string> checkCount(const char* field, std::size_t count, const char* unit,
                                      const char* limit_name, std::size_t limit) {
  if (count <= limit) return std::nullopt;
  return std::string(field) + " has " + std::to_string(count) + " " + unit + ", more than " +
         limit_name + " = " + std::to_string(limit);
}

/// An id with where it came from, for the duplicate and interaction checks.
struct IdEntry {
  EntityId id = 0;
  bool is_object = false;
  std::size_t index = 0;

  std::string field() const {
    return FieldName{is_object ? "objects" : "humans", index, "id"}.str();
  }
};

/// The first problem with `scene`, as "<function>: <field> = <value> <reason>", or nullopt.
std::optional<std::string> findProblem(const Scene& scene, const SceneLimits& limits) {
  // 1. Sizes, before any element is looked at.
  if (auto p =
          checkCount("humans", scene.humans.size(), "entries", "max_humans", limits.max_humans)) {
    return p;
  }
  if (auto p = checkCount("objects", scene.objects.size(), "entries", "max_objects",
                          limits.max_objects)) {
    return p;
  }
  if (auto p = checkCount("room", scene.room.size(), "points", "max_room_points",
                          limits.max_room_points)) {
    return p;
  }
  if (auto p = checkCount("interactions", scene.interactions.size(), "entries", "max_interactions",
                          limits.max_interactions)) {
    return p;
  }
  if (auto p = checkCount("identifier", scene.identifier.size(), "bytes", "max_identifier_length",
                          limits.max_identifier_length)) {
    return p;
  }
  if (!scene.room.empty() && scene.room.size() < 3) {
    return "room has " + std::to_string(scene.room.size()) +
           (scene.room.size() == 1 ? " point" : " points") + "; a polygon needs at least 3";
  }

  // 2. Each field of each element.
  for (std::size_t i = 0; i < scene.humans.size(); ++i) {
    const Human& h = scene.humans[i];
    if (auto p = checkCoordinate({"humans", i, "x"}, h.x, limits)) return p;
    if (auto p = checkCoordinate({"humans", i, "y"}, h.y, limits)) return p;
    if (auto p = checkFinite({"humans", i, "yaw"}, h.yaw)) return p;
    if (auto p = checkFinite({"humans", i, "vx"}, h.vx)) return p;
    if (auto p = checkFinite({"humans", i, "vy"}, h.vy)) return p;
    const double speed = std::hypot(h.vx, h.vy);
    if (!(speed <= limits.max_speed_mps)) {
      return FieldName{"humans", i, ""}.str() + " speed hypot(vx, vy) = " + num(speed) +
             " m/s is above max_speed_mps = " + num(limits.max_speed_mps);
    }
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    if (auto p = checkCoordinate({"objects", i, "x"}, o.x, limits)) return p;
    if (auto p = checkCoordinate({"objects", i, "y"}, o.y, limits)) return p;
    if (auto p = checkFinite({"objects", i, "yaw"}, o.yaw)) return p;
  }
  for (std::size_t i = 0; i < scene.room.size(); ++i) {
    if (auto p = checkCoordinate({"room", i, "x"}, scene.room[i].x(), limits)) return p;
    if (auto p = checkCoordinate({"room", i, "y"}, scene.room[i].y(), limits)) return p;
  }

  // 3. Ids: one space shared by humans and objects. Sorted copy: O(n log n). The copy lives in
  // a per-thread buffer so that validating a valid scene allocates nothing in steady state
  // (the engine promises allocation-free inference once warm).
  thread_local std::vector<IdEntry> ids;
  ids.clear();
  for (std::size_t i = 0; i < scene.humans.size(); ++i) {
    ids.push_back({scene.humans[i].id, false, i});
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    ids.push_back({scene.objects[i].id, true, i});
  }
  const auto entryOrder = [](const IdEntry& l, const IdEntry& r) {
    if (l.id != r.id) return l.id < r.id;
    if (l.is_object != r.is_object) return r.is_object;  // humans first
    return l.index < r.index;
  };
  std::sort(ids.begin(), ids.end(), entryOrder);
  for (std::size_t k = 1; k < ids.size(); ++k) {
    if (ids[k].id == ids[k - 1].id) {
      return ids[k].field() + " = " + std::to_string(ids[k].id) + " duplicates " +
             ids[k - 1].field();
    }
  }
  const auto lookup = [](EntityId id) -> const IdEntry* {
    const auto it = std::lower_bound(ids.begin(), ids.end(), id,
                                     [](const IdEntry& e, EntityId v) { return e.id < v; });
    return (it != ids.end() && it->id == id) ? &*it : nullptr;
  };

  // 4. Interactions.
  for (std::size_t k = 0; k < scene.interactions.size(); ++k) {
    const Interaction& link = scene.interactions[k];
    const IdEntry* a = lookup(link.a);
    if (a == nullptr) {
      return FieldName{"interactions", k, "a"}.str() + " = " + std::to_string(link.a) +
             " names no human or object";
    }
    const IdEntry* b = lookup(link.b);
    if (b == nullptr) {
      return FieldName{"interactions", k, "b"}.str() + " = " + std::to_string(link.b) +
             " names no human or object";
    }
    if (link.a == link.b) {
      return FieldName{"interactions", k, ""}.str() + " links " + std::to_string(link.a) +
             " to itself";
    }
    if (a->is_object && b->is_object) {
      return FieldName{"interactions", k, ""}.str() + " links two objects (" +
             std::to_string(link.a) + ", " + std::to_string(link.b) + ")";
    }
  }

  // 5. Room area (an empty room means "no walls known" and is fine).
  if (!scene.room.empty()) {
    const double area = std::abs(signedArea(scene.room));
    if (!(area >= limits.min_room_area_m2)) {
      return "room area " + num(area) +
             " m^2 is below min_room_area_m2 = " + num(limits.min_room_area_m2);
    }
  }

  // 6. Score.
  if (scene.score && !(*scene.score >= 0.0 && *scene.score <= 100.0)) {
    return "score = " + num(*scene.score) + " is not in [0, 100]";
  }
  return std::nullopt;
}

}  // namespace

void validateScene(const Scene& scene, const SceneLimits& limits) {
  if (auto problem = findProblem(scene, limits)) {
    throw InvalidSceneError("validateScene: " + *problem);
  }
}

std::optional<std::string> checkScene(const Scene& scene, const SceneLimits& limits) {
  try {
    if (auto problem = findProblem(scene, limits)) return "checkScene: " + *problem;
    return std::nullopt;
  } catch (const std::exception& e) {
    return std::string("checkScene: cannot check the scene: ") + e.what();
  } catch (...) {
    return std::string("checkScene: cannot check the scene");
  }
}

}  // namespace sngnn2d
