#include "sngnn2d/component/messages.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "sngnn2d/adapters/costmap.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d::component {
namespace {

// "sceneFromMsg: <field> = <value> is not finite" (base/check.hpp).
void requireFinite(double v, const std::string& field) {
  check::finite<InvalidSceneError>(v, "sceneFromMsg", field);
}

// Both scene types have the same accessors: one implementation for the two.
void requireAtMost(std::size_t count, std::size_t limit, const char* field, const char* unit,
                   const char* limit_name) {
  if (count > limit) {
    throw InvalidSceneError("sceneFromMsg: " + std::string(field) + " has " +
                            std::to_string(count) + " " + unit + ", more than " + limit_name +
                            " = " + std::to_string(limit));
  }
}

template <typename SceneMsg>
SceneInput convertScene(const SceneMsg& in, const SceneLimits& limits) {
  // Sizes first: nothing below copies or iterates more than the limits allow.
  requireAtMost(in.humans().size(), limits.max_humans, "humans", "entries", "max_humans");
  requireAtMost(in.objects().size(), limits.max_objects, "objects", "entries", "max_objects");
  requireAtMost(in.walls().points().size(), limits.max_room_points, "walls.points", "points",
                "max_room_points");
  requireAtMost(in.interactions().size(), limits.max_interactions, "interactions", "entries",
                "max_interactions");
  requireAtMost(in.header().frame_id().size(), kMaxFrameIdLength, "header.frame_id", "bytes",
                "kMaxFrameIdLength");

  SceneInput out;
  out.robot_id = in.robot_id().to_string();
  out.stamp = in.header().stamp();
  out.frame_id = in.header().frame_id();
  out.sequence_number = in.sequence_number();
  out.robot_pose_msg = in.robot_pose();

  const auto& p = in.robot_pose().position();
  requireFinite(p.x(), "robot_pose.position.x");
  requireFinite(p.y(), "robot_pose.position.y");
  requireFinite(p.z(), "robot_pose.position.z");
  const double yaw = yawFromQuaternion(in.robot_pose().orientation(), "robot_pose.orientation");
  out.robot_pose = {p.x(), p.y(), yaw};

  // Frame -> robot frame: p_r = R(-yaw) (p - t).
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  auto toRobot = [&](double x, double y) {
    const double dx = x - p.x();
    const double dy = y - p.y();
    return Point2(c * dx + s * dy, -s * dx + c * dy);
  };

  // Non-finite values are named as sent, before the transform mixes x and y.
  auto field = [](const char* array, std::size_t i, const char* name) {
    return std::string(array) + "[" + std::to_string(i) + "]." + name;
  };
  for (std::size_t i = 0; i < in.humans().size(); ++i) {
    const auto& h = in.humans()[i];
    requireFinite(h.x(), field("humans", i, "x"));
    requireFinite(h.y(), field("humans", i, "y"));
    requireFinite(h.yaw(), field("humans", i, "yaw"));
    requireFinite(h.vx(), field("humans", i, "vx"));
    requireFinite(h.vy(), field("humans", i, "vy"));
  }
  for (std::size_t i = 0; i < in.objects().size(); ++i) {
    const auto& o = in.objects()[i];
    requireFinite(o.x(), field("objects", i, "x"));
    requireFinite(o.y(), field("objects", i, "y"));
    requireFinite(o.yaw(), field("objects", i, "yaw"));
  }
  for (std::size_t i = 0; i < in.walls().points().size(); ++i) {
    const auto& w = in.walls().points()[i];
    requireFinite(w.x(), field("walls.points", i, "x"));
    requireFinite(w.y(), field("walls.points", i, "y"));
  }

  Scene& scene = out.scene;
  scene.identifier = out.robot_id + "#" + std::to_string(out.sequence_number);
  scene.humans.reserve(in.humans().size());
  for (const auto& h : in.humans()) {
    const Point2 q = toRobot(h.x(), h.y());
    Human human;
    human.id = h.id();
    human.x = q.x();
    human.y = q.y();
    human.yaw = wrapAngle(h.yaw() - yaw);
    human.vx = c * h.vx() + s * h.vy();
    human.vy = -s * h.vx() + c * h.vy();
    scene.humans.push_back(human);
  }
  scene.objects.reserve(in.objects().size());
  for (const auto& o : in.objects()) {
    const Point2 q = toRobot(o.x(), o.y());
    Object object;
    object.id = o.id();
    object.x = q.x();
    object.y = q.y();
    object.yaw = wrapAngle(o.yaw() - yaw);
    scene.objects.push_back(object);
  }
  scene.room.reserve(in.walls().points().size());
  for (const auto& w : in.walls().points()) scene.room.push_back(toRobot(w.x(), w.y()));
  scene.interactions.reserve(in.interactions().size());
  for (const auto& i : in.interactions()) scene.interactions.push_back({i.a(), i.b()});
  return out;
}

template <typename SceneMsg>
void convertToMsg(const Scene& scene, SceneMsg& out) {
  out.robot_pose(geo::Pose_{});
  out.robot_pose().orientation(quaternionFromYaw(0.0));
  std::vector<msg::Human_> humans;
  humans.reserve(scene.humans.size());
  for (const Human& h : scene.humans) {
    msg::Human_ m;
    m.id(h.id);
    m.x(h.x);
    m.y(h.y);
    m.yaw(h.yaw);
    m.vx(h.vx);
    m.vy(h.vy);
    humans.push_back(m);
  }
  out.humans(std::move(humans));
  std::vector<msg::Object_> objects;
  objects.reserve(scene.objects.size());
  for (const Object& o : scene.objects) {
    msg::Object_ m;
    m.id(o.id);
    m.x(o.x);
    m.y(o.y);
    m.yaw(o.yaw);
    objects.push_back(m);
  }
  out.objects(std::move(objects));
  std::vector<geo::Point32_> points;
  points.reserve(scene.room.size());
  for (const Point2& p : scene.room) {
    geo::Point32_ m;
    m.x(static_cast<float>(p.x()));
    m.y(static_cast<float>(p.y()));
    points.push_back(m);
  }
  out.walls().points(std::move(points));
  std::vector<msg::Interaction_> interactions;
  interactions.reserve(scene.interactions.size());
  for (const Interaction& i : scene.interactions) {
    msg::Interaction_ m;
    m.a(i.a);
    m.b(i.b);
    interactions.push_back(m);
  }
  out.interactions(std::move(interactions));
}

template <typename MapMsg>
void fillMap(const SceneInput& in, const MapF& cost, const ModelHeader& model, const MapMeta& meta,
             const std::string& robot_frame, MapMsg& out) {
  out.header().stamp(in.stamp);
  out.header().frame_id(robot_frame);
  out.robot_id(in.robot_id);
  out.sequence_number(in.sequence_number);
  auto& info = out.info();
  info.resolution(static_cast<float>(kCellSpacingM));
  info.width(static_cast<std::uint32_t>(cost.cols()));
  info.height(static_cast<std::uint32_t>(cost.rows()));
  geo::Pose_ origin;
  origin.position().x(kMapHalfWidthM);  // cell (0, 0): 4 m ahead, 4 m to the left
  origin.position().y(kMapHalfWidthM);
  origin.orientation(quaternionFromYaw(0.0));
  info.origin(origin);
  out.scene_frame_id(in.frame_id);
  out.robot_pose(in.robot_pose_msg);
  // MapF is row-major: its storage is already the engine's cell order.
  out.cost().assign(cost.data(), cost.data() + cost.size());
  out.model().name(model.name);
  out.model().version(model.version);
  out.model().trained(model.trained);
  out.timing().graph_us(meta.graph_us);
  out.timing().inference_us(meta.inference_us);
  out.timing().scene_age_us(meta.scene_age_us);
}

template <typename MapMsg>
MapF mapFromMsg(const MapMsg& in) {
  if (in.info().width() != static_cast<std::uint32_t>(kMapSize) ||
      in.info().height() != static_cast<std::uint32_t>(kMapSize) ||
      in.cost().size() != static_cast<std::size_t>(kMapCells)) {
    throw std::invalid_argument("costFromMsg: map is " + std::to_string(in.info().height()) +
                                " x " + std::to_string(in.info().width()) + " with " +
                                std::to_string(in.cost().size()) + " values, expected 73 x 73");
  }
  MapF map(kMapSize, kMapSize);
  std::copy(in.cost().begin(), in.cost().end(), map.data());
  return map;
}

}  // namespace

builtin_interfaces::msg::dds_::Time_ stampNow() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  builtin_interfaces::msg::dds_::Time_ t;
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return t;
}

std::optional<double> stampAgeUs(const builtin_interfaces::msg::dds_::Time_& stamp) {
  if (stamp.sec() == 0 && stamp.nanosec() == 0) return std::nullopt;
  const double now_us =
      std::chrono::duration<double, std::micro>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  return now_us - (static_cast<double>(stamp.sec()) * 1e6 + stamp.nanosec() * 1e-3);
}

double yawFromQuaternion(const geo::Quaternion_& q, const std::string& field) {
  const double v[4] = {q.x(), q.y(), q.z(), q.w()};
  const char* names[4] = {".x", ".y", ".z", ".w"};
  for (int i = 0; i < 4; ++i) requireFinite(v[i], field + names[i]);
  const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
  if (std::abs(norm - 1.0) > 1e-3) {
    throw InvalidSceneError("sceneFromMsg: " + field + " has length " + check::num(norm) +
                            ", expected a unit quaternion (the identity is w = 1)");
  }
  if (std::abs(v[0]) > 1e-3 || std::abs(v[1]) > 1e-3) {
    throw InvalidSceneError("sceneFromMsg: " + field + " = (" + check::num(v[0]) + ", " +
                            check::num(v[1]) + ", " + check::num(v[2]) + ", " + check::num(v[3]) +
                            ") is not a rotation about z (scenes are planar)");
  }
  return 2.0 * std::atan2(v[2], v[3]);
}

geo::Quaternion_ quaternionFromYaw(double yaw) {
  geo::Quaternion_ q;
  q.x(0.0);
  q.y(0.0);
  q.z(std::sin(yaw / 2.0));
  q.w(std::cos(yaw / 2.0));
  return q;
}

SceneInput sceneFromMsg(const msg::Scene_& in, const SceneLimits& limits) {
  return convertScene(in, limits);
}
SceneInput sceneFromMsg(const msg::KeyedScene_& in, const SceneLimits& limits) {
  return convertScene(in, limits);
}

void sceneToMsg(const Scene& scene, msg::Scene_& out) {
  convertToMsg(scene, out);
}
void sceneToMsg(const Scene& scene, msg::KeyedScene_& out) {
  convertToMsg(scene, out);
}

void fillCostMap(const SceneInput& in, const MapF& cost, const ModelHeader& model,
                 const MapMeta& meta, const std::string& robot_frame, msg::CostMap_& out) {
  fillMap(in, cost, model, meta, robot_frame, out);
}
void fillCostMap(const SceneInput& in, const MapF& cost, const ModelHeader& model,
                 const MapMeta& meta, const std::string& robot_frame, msg::KeyedCostMap_& out) {
  fillMap(in, cost, model, meta, robot_frame, out);
}

MapF costFromMsg(const msg::CostMap_& in) {
  return mapFromMsg(in);
}
MapF costFromMsg(const msg::KeyedCostMap_& in) {
  return mapFromMsg(in);
}

void fillOccupancyGrid(const MapF& cost, const builtin_interfaces::msg::dds_::Time_& stamp,
                       const std::string& robot_frame, nav::OccupancyGrid_& out) {
  // The adapters own the Nav2 translation table and the reordering into OccupancyGrid order.
  const adapters::OccupancyGrid grid = adapters::toOccupancyGrid(cost, {}, robot_frame);
  out.header().stamp(stamp);
  out.header().frame_id(grid.frame_id);
  auto& info = out.info();
  info.map_load_time(stamp);
  info.resolution(static_cast<float>(grid.resolution));
  info.width(grid.width);
  info.height(grid.height);
  geo::Pose_ origin;
  origin.position().x(grid.origin.x);
  origin.position().y(grid.origin.y);
  origin.orientation(quaternionFromYaw(grid.origin.yaw));
  info.origin(origin);
  out.data(grid.data);
}

}  // namespace sngnn2d::component
