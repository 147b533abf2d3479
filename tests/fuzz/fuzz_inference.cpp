// fuzz_inference: scene -> validation -> graph -> inference on structurally decoded scenes.
//
// The bytes are decoded into a Scene (format below): counts up to somewhat beyond the SceneLimits
// maxima, coordinates from 1e-300 to 1e300 with NaN, infinities and subnormals, degenerate rooms
// (collinear, repeated, self-intersecting, tiny), the same interaction many times. Then:
//  - checkScene and validateScene agree;
//  - an invalid scene: Engine::infer throws InvalidSceneError (and nothing else);
//  - a valid scene: the graph satisfies the invariants of docs/conventions.md ("The graph"), and
//    the map (once through Engine::infer, once through Engine::forward on the checked graph,
//    bitwise equal) is 73 x 73, finite, within [0, 1] (docs/conventions.md, "Value meaning").
// A failed check aborts. The model: initRandomModel with the default (paper) architecture, made
// once; untrained weights exercise the same code as trained ones.
//
// Limits: the SceneLimits defaults, or limits decoded from the input within the defaults (flag
// bit 0). SNGNN2D_FUZZ_LIMITS=node instead applies the widest limits validate(NodeConfig)
// accepts (a configured sngnn2d_node), through GraphBuilder and Engine::forward (README.md).
//
// Input format (ByteReader: past the end everything reads as 0):
//   u8 flags                bit 0: decoded limits follow
//   [limits]                u8 max_humans, u8 max_objects, u16 max_room_points,
//                           u16 max_interactions, u16 coordinate limit (x 100/65535 m)
//   humans                  count upTo(72); each: id, x, y, yaw, velocity
//   objects                 count upTo(72); each: id, x, y, yaw
//   room                    u8 mode % 8, count upTo(264), then the mode's parameters
//   interactions            count upTo(528); each: one link selector (SceneDecoder::links)
//   score                   u8 (< 128: none), then a value
//   identifier              length upTo(300), bytes
// Numbers: u8 selector s; s < 192: (u16 / 32767.5 - 1) * scale[s % 6]; s < 224: a special value
// (kSpecial); s < 240: a raw IEEE double (8 bytes); else the previous number again.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_common.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/types.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::fuzz {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr double kPi = std::numbers::pi;

constexpr std::size_t kMaxHumansDecoded = 72;         // SceneLimits: 64
constexpr std::size_t kMaxObjectsDecoded = 72;        // 64
constexpr std::size_t kMaxRoomPointsDecoded = 264;    // 256
constexpr std::size_t kMaxInteractionsDecoded = 528;  // 512
constexpr std::size_t kMaxIdentifierDecoded = 300;    // 256

constexpr std::array<double, 6> kScales = {0.5, 4.0, 8.0, 30.0, 100.0, 150.0};
const std::array<double, 32> kSpecial = {0.0,
                                         -0.0,
                                         1e-300,
                                         -1e-300,
                                         std::numeric_limits<double>::denorm_min(),
                                         -std::numeric_limits<double>::denorm_min(),
                                         1e300,
                                         -1e300,
                                         kMax,
                                         -kMax,
                                         kInf,
                                         -kInf,
                                         kNaN,
                                         -kNaN,
                                         100.0,
                                         -100.0,
                                         std::nextafter(100.0, kInf),
                                         std::nextafter(-100.0, -kInf),
                                         4.0,
                                         -4.0,
                                         std::nextafter(4.0, 0.0),
                                         std::nextafter(4.0, kInf),
                                         kCellSpacingM / 2.0,
                                         1e-9,
                                         1e-12,
                                         1e-5,
                                         std::numeric_limits<double>::min(),
                                         50.0,
                                         -50.0,
                                         1.0,
                                         2.0 * kPi,
                                         -kPi};

// Selectors of the number encoding.
constexpr std::uint8_t kSelSpecial = 192;
constexpr std::uint8_t kSelRaw = 224;
constexpr std::uint8_t kSelRepeat = 240;

class SceneDecoder {
 public:
  explicit SceneDecoder(ByteReader& r) : r_(r) {}

  double number() {
    const std::uint8_t sel = r_.u8();
    double v;
    if (sel < kSelSpecial) {
      v = (r_.u16() / 32767.5 - 1.0) * kScales[sel % kScales.size()];
    } else if (sel < kSelRaw) {
      v = kSpecial[sel - kSelSpecial];
    } else if (sel < kSelRepeat) {
      v = r_.rawDouble();
    } else {
      v = previous_;
    }
    previous_ = v;
    return v;
  }
  Point2 point() {
    const double x = number();
    return {x, number()};
  }

  /// Index-derived ids are unique (humans 1.., objects 101..); some selectors give a duplicate
  /// of an earlier id or any int32.
  EntityId id(EntityId natural) {
    const std::uint8_t sel = r_.u8();
    EntityId v = natural;
    if (sel >= 240) {
      v = r_.i32();
    } else if (sel >= 224 && !ids_.empty()) {
      v = ids_[r_.u8() % ids_.size()];
    }
    ids_.push_back(v);
    return v;
  }

  SceneLimits limits() {
    SceneLimits l;
    l.max_humans = r_.u8() % (l.max_humans + 1);
    l.max_objects = r_.u8() % (l.max_objects + 1);
    l.max_room_points = r_.u16() % (l.max_room_points + 1);
    l.max_interactions = r_.u16() % (l.max_interactions + 1);
    l.max_abs_coordinate_m = r_.u16() * (l.max_abs_coordinate_m / 65535.0);
    return l;
  }

  void humans(Scene& s) {
    const std::size_t n = r_.upTo(kMaxHumansDecoded);
    for (std::size_t k = 0; k < n; ++k) {
      Human h;
      h.id = id(static_cast<EntityId>(k + 1));
      h.x = number();
      h.y = number();
      h.yaw = number();
      if (r_.u8() >= 192) {  // moving
        h.vx = number();
        h.vy = number();
      }
      s.humans.push_back(h);
    }
  }

  void objects(Scene& s) {
    const std::size_t n = r_.upTo(kMaxObjectsDecoded);
    for (std::size_t k = 0; k < n; ++k) {
      Object o;
      o.id = id(static_cast<EntityId>(k + 101));
      o.x = number();
      o.y = number();
      o.yaw = number();
      s.objects.push_back(o);
    }
  }

  void room(Scene& s) {
    const int mode = r_.u8() % 8;
    const std::size_t n = r_.upTo(kMaxRoomPointsDecoded);
    std::vector<Point2>& p = s.room;
    const auto onCircle = [&](std::size_t count, bool star) {
      const Point2 c = point();
      const double radius = number();
      const double phase = number();
      const double sign = r_.u8() & 1 ? -1.0 : 1.0;  // clockwise or counter-clockwise
      const std::size_t step = star ? 1 + r_.u8() : 1;
      for (std::size_t k = 0; k < count; ++k) {
        const double a = phase + sign * 2.0 * kPi * static_cast<double>((k * step) % count) /
                                     static_cast<double>(count);
        p.push_back(c + radius * Point2(std::cos(a), std::sin(a)));
      }
    };
    switch (mode) {
      case 0:  // free points
        for (std::size_t k = 0; k < n; ++k) p.push_back(point());
        break;
      case 1:  // regular polygon: centre, radius, phase, u8 orientation
        onCircle(n, false);
        break;
      case 2: {  // collinear, in any order along the line: a, d, then u16 t per point
        const Point2 a = point();
        const Point2 d = point();
        for (std::size_t k = 0; k < n; ++k) p.push_back(a + d * r_.unit());
        break;
      }
      case 3: {  // one point repeated
        const Point2 a = point();
        p.assign(n, a);
        break;
      }
      case 4:               // star polygon {n / step}: self-intersecting, or revisiting vertices
        onCircle(n, true);  // as 1, then u8 step - 1
        break;
      case 5: {  // SocNav1-like rectangle, the first point repeated (closed) and duplicates
        const Point2 a = point();
        const Point2 b = point();
        const std::array<Point2, 4> corners = {a, Point2(b.x(), a.y()), b, Point2(a.x(), b.y())};
        for (std::size_t k = 0; k < n; ++k) p.push_back(corners[(k / (1 + r_.u8() % 4)) % 4]);
        break;
      }
      case 6: {  // tiny: a right triangle at c of legs scale, area around min_room_area_m2
        const Point2 c = point();
        const double mantissa = r_.unit() + 0.5;
        const double scale = std::ldexp(mantissa, -(r_.u8() % 24));
        p = {c, c + Point2(scale, 0.0), c + Point2(0.0, scale)};
        break;
      }
      default: {  // rectangle whose edges carry extra collinear vertices
        const Point2 a = point();
        const Point2 b = point();
        const std::array<Point2, 4> corners = {a, Point2(b.x(), a.y()), b, Point2(a.x(), b.y())};
        const std::size_t per_edge = std::max<std::size_t>(1, n / 4);
        for (int e = 0; e < 4; ++e) {
          for (std::size_t k = 0; k < per_edge; ++k) {
            const double t = static_cast<double>(k) / static_cast<double>(per_edge);
            p.push_back(corners[e] + t * (corners[(e + 1) % 4] - corners[e]));
          }
        }
        break;
      }
    }
  }

  void links(Scene& s) {
    const std::size_t n = r_.upTo(kMaxInteractionsDecoded);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint8_t sel = r_.u8();
      Interaction link;
      if (sel < 128 && !ids_.empty()) {  // two known ids
        link.a = ids_[r_.u8() % ids_.size()];
        link.b = ids_[r_.u8() % ids_.size()];
      } else if (sel < 192 && !s.interactions.empty()) {  // the previous pair, maybe reversed
        link = s.interactions.back();
        if (sel >= 160) std::swap(link.a, link.b);
      } else if (sel < 224 && !ids_.empty()) {  // an id with itself
        link.a = link.b = ids_[r_.u8() % ids_.size()];
      } else {
        link.a = r_.i32();
        link.b = r_.i32();
      }
      s.interactions.push_back(link);
    }
  }

  void rest(Scene& s) {
    if (r_.u8() >= 128) s.score = r_.u8() < 128 ? 100.0 * r_.unit() : number();
    const std::size_t n = r_.upTo(kMaxIdentifierDecoded);
    for (std::size_t k = 0; k < n; ++k) s.identifier.push_back(static_cast<char>(r_.u8()));
  }

 private:
  ByteReader& r_;
  double previous_ = 0.0;
  std::vector<EntityId> ids_;
};

struct Decoded {
  Scene scene;
  SceneLimits limits;
  bool default_limits = true;
};

/// Set SNGNN2D_FUZZ_LIMITS=node to fuzz with the widest limits a sngnn2d_node configuration may
/// set (validate(NodeConfig): counts up to 1e5 / 1e6, any finite coordinate limit).
bool nodeLimits() {
  static const bool node = [] {
    const char* mode = std::getenv("SNGNN2D_FUZZ_LIMITS");
    return mode != nullptr && std::string(mode) == "node";
  }();
  return node;
}

Decoded decode(const std::uint8_t* data, std::size_t size) {
  ByteReader r(data, size);
  SceneDecoder d(r);
  Decoded out;
  const std::uint8_t flags = r.u8();
  if (flags & 1) {
    out.limits = d.limits();
    out.default_limits = false;
  }
  if (nodeLimits()) {
    out.limits = SceneLimits{};
    out.limits.max_humans = out.limits.max_objects = out.limits.max_room_points = 100000;
    out.limits.max_interactions = 1000000;
    out.limits.max_abs_coordinate_m = kMax;
    out.limits.max_speed_mps = kMax;
    out.default_limits = false;
  }
  d.humans(out.scene);
  d.objects(out.scene);
  d.room(out.scene);
  d.links(out.scene);
  d.rest(out.scene);
  return out;
}

// ---- Checks ---------------------------------------------------------------------------------

const Engine& engine() {
  static const Engine e(initRandomModel(ArchitectureOptions{}, 20240605));
  return e;
}

std::optional<std::string> verdict(const Scene& scene, const SceneLimits& limits) {
  const std::optional<std::string> checked = checkScene(scene, limits);
  std::optional<std::string> validated;
  try {
    validateScene(scene, limits);
  } catch (const InvalidSceneError& e) {
    validated = e.what();
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "validateScene", e);
  }
  SNGNN2D_FUZZ_CHECK(checked.has_value() == validated.has_value(),
                     "checkScene: " + checked.value_or("valid") +
                         " / validateScene: " + validated.value_or("valid"));
  return checked;
}

/// The (source, destination) node types of each relation (docs/conventions.md).
std::pair<NodeType, NodeType> endpoints(int relation) {
  using T = NodeType;
  // clang-format off
  static constexpr std::array<std::pair<T, T>, kFirstLatticeRelation> kEnds = {{
      {T::Human, T::Room},   {T::Room, T::Human},   {T::Object, T::Room},  {T::Room, T::Object},
      {T::Wall, T::Room},    {T::Room, T::Wall},    {T::Human, T::Human},  {T::Human, T::Object},
      {T::Object, T::Human}, {T::Human, T::Grid},   {T::Grid, T::Human},   {T::Object, T::Grid},
      {T::Grid, T::Object},  {T::Wall, T::Grid},    {T::Grid, T::Wall},
  }};
  // clang-format on
  return relation < kFirstLatticeRelation ? kEnds[relation] : std::pair{T::Grid, T::Grid};
}

void checkGraph(const Scene& scene, const GraphBuilder& builder, const Graph& g) {
  const int grid = builder.geometry().grid_n;
  const auto walls = builder.wallSegments(scene.room);
  SNGNN2D_FUZZ_CHECK(g.grid_n == grid && g.room_node == grid * grid, "grid part");
  SNGNN2D_FUZZ_CHECK(
      g.num_humans == static_cast<int>(scene.humans.size()) &&
          g.num_objects == static_cast<int>(scene.objects.size()) &&
          g.num_walls == static_cast<int>(walls.size()),
      "entity counts " + std::to_string(g.num_walls) + " walls vs " + std::to_string(walls.size()));
  SNGNN2D_FUZZ_CHECK(g.first_human == g.room_node + 1 &&
                         g.first_object == g.first_human + g.num_humans &&
                         g.first_wall == g.first_object + g.num_objects &&
                         g.num_nodes == g.first_wall + g.num_walls,
                     "node ranges");
  SNGNN2D_FUZZ_CHECK(g.types.size() == static_cast<std::size_t>(g.num_nodes) &&
                         g.features.size() == static_cast<std::size_t>(g.num_nodes) * kNumFeatures,
                     "storage sizes");
  for (int v = 0; v < g.num_nodes; ++v) {
    const NodeType expected = v < g.room_node      ? NodeType::Grid
                              : v == g.room_node   ? NodeType::Room
                              : v < g.first_object ? NodeType::Human
                              : v < g.first_wall   ? NodeType::Object
                                                   : NodeType::Wall;
    SNGNN2D_FUZZ_CHECK(g.types[v] == expected, "type of node " + std::to_string(v));
    const float* row = &g.features[static_cast<std::size_t>(v) * kNumFeatures];
    for (int f = 0; f < kNumFeatures; ++f) {
      SNGNN2D_FUZZ_CHECK(std::isfinite(row[f]), "feature " + std::to_string(f) + " of node " +
                                                    std::to_string(v) + " is not finite");
    }
    for (int t = 0; t < kNumNodeTypes; ++t) {
      SNGNN2D_FUZZ_CHECK(row[t] == (t == static_cast<int>(expected) ? 1.0f : 0.0f),
                         "one-hot of node " + std::to_string(v));
    }
  }
  for (int r = 0; r < kNumRelations; ++r) {
    const RelationEdges& rel = g.relations[r];
    const std::string name = relationName(r);
    SNGNN2D_FUZZ_CHECK(rel.pending.empty(), name + ": pending edges left");
    SNGNN2D_FUZZ_CHECK(rel.offsets.size() == rel.dst.size() + 1 && rel.offsets.front() == 0 &&
                           rel.offsets.back() == static_cast<std::int32_t>(rel.src.size()) &&
                           rel.norm.size() == rel.src.size(),
                       name + ": CSR sizes");
    const auto [src_type, dst_type] = endpoints(r);
    std::set<std::pair<int, int>> seen;
    for (std::size_t d = 0; d < rel.dst.size(); ++d) {
      const int dst = rel.dst[d];
      SNGNN2D_FUZZ_CHECK(dst >= 0 && dst < g.num_nodes && g.types[dst] == dst_type,
                         name + ": destination " + std::to_string(dst));
      SNGNN2D_FUZZ_CHECK(d == 0 || rel.dst[d - 1] < dst, name + ": destinations not ascending");
      SNGNN2D_FUZZ_CHECK(rel.offsets[d] < rel.offsets[d + 1], name + ": empty destination");
      double sum = 0.0;
      for (int e = rel.offsets[d]; e < rel.offsets[d + 1]; ++e) {
        const int src = rel.src[e];
        SNGNN2D_FUZZ_CHECK(src >= 0 && src < g.num_nodes && g.types[src] == src_type,
                           name + ": source " + std::to_string(src));
        SNGNN2D_FUZZ_CHECK(seen.insert({src, dst}).second, name + ": duplicate edge");
        SNGNN2D_FUZZ_CHECK(rel.norm[e] > 0.0f && rel.norm[e] <= 1.0f, name + ": norm");
        sum += rel.norm[e];
      }
      SNGNN2D_FUZZ_CHECK(std::abs(sum - 1.0) < 1e-4,
                         name + ": norms of a destination sum to " + std::to_string(sum));
    }
  }
  // Every entity is linked with the room, both ways; nothing else reaches the room.
  const auto edges = [&](Relation r) { return g.relations[static_cast<int>(r)].numEdges(); };
  SNGNN2D_FUZZ_CHECK(edges(Relation::HumanToRoom) == scene.humans.size() &&
                         edges(Relation::RoomToHuman) == scene.humans.size() &&
                         edges(Relation::ObjectToRoom) == scene.objects.size() &&
                         edges(Relation::RoomToObject) == scene.objects.size() &&
                         edges(Relation::WallToRoom) == walls.size() &&
                         edges(Relation::RoomToWall) == walls.size(),
                     "room links");
  // An interaction gives one pair of edges, however often it is listed.
  std::set<std::pair<EntityId, EntityId>> pairs;
  for (const Interaction& i : scene.interactions) pairs.insert(std::minmax(i.a, i.b));
  SNGNN2D_FUZZ_CHECK(edges(Relation::HumanHuman) + edges(Relation::HumanToObject) +
                             edges(Relation::ObjectToHuman) ==
                         2 * pairs.size(),
                     "interaction edges for " + std::to_string(pairs.size()) + " pairs");
  SNGNN2D_FUZZ_CHECK(edges(Relation::HumanToGrid) == edges(Relation::GridToHuman) &&
                         edges(Relation::ObjectToGrid) == edges(Relation::GridToObject) &&
                         edges(Relation::WallToGrid) == edges(Relation::GridToWall) &&
                         edges(Relation::HumanToGrid) <= scene.humans.size() &&
                         edges(Relation::ObjectToGrid) <= scene.objects.size(),
                     "grounding");
}

void checkMap(const MapF& map, const char* how) {
  SNGNN2D_FUZZ_CHECK(map.rows() == kMapSize && map.cols() == kMapSize,
                     std::string(how) + ": map of " + std::to_string(map.rows()) + " x " +
                         std::to_string(map.cols()));
  for (Eigen::Index k = 0; k < map.size(); ++k) {
    const float v = map.data()[k];
    SNGNN2D_FUZZ_CHECK(std::isfinite(v) && v >= 0.0f && v <= 1.0f,
                       std::string(how) + ": cell " + std::to_string(k) + " = " +
                           std::to_string(v) + " is not an acceptability in [0, 1]");
  }
}

}  // namespace
}  // namespace sngnn2d::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sngnn2d;
  using namespace sngnn2d::fuzz;
  const Decoded in = decode(data, size);
  const Engine& e = engine();
  const std::optional<std::string> problem = verdict(in.scene, in.limits);
  if (verbose()) {
    note(problem.value_or("valid: " + std::to_string(in.scene.humans.size()) + " humans, " +
                          std::to_string(in.scene.objects.size()) + " objects, " +
                          std::to_string(in.scene.room.size()) + " room points, " +
                          std::to_string(in.scene.interactions.size()) + " interactions"));
  }

  if (problem) {
    if (in.default_limits) {  // the engine validates with the same (default) limits
      try {
        e.infer(in.scene);
        fail(__FILE__, __LINE__, "Engine::infer accepted an invalid scene: " + *problem);
      } catch (const InvalidSceneError&) {
      } catch (const std::exception& ex) {
        failUnexpected(__FILE__, __LINE__, "Engine::infer", ex);
      }
    }
    return 0;
  }

  Graph graph;
  MapF forwarded;
  try {
    e.graphBuilder().build(in.scene, graph);
    checkGraph(in.scene, e.graphBuilder(), graph);
    e.forward(graph, forwarded);
  } catch (const std::exception& ex) {
    failUnexpected(__FILE__, __LINE__, "GraphBuilder::build / Engine::forward", ex);
  }
  checkMap(forwarded, "Engine::forward");
  if (verbose()) {
    note(std::to_string(graph.num_nodes) + " nodes, " + std::to_string(graph.numEdges()) +
         " edges, map checked");
  }
  if (!in.default_limits) return 0;  // Engine::infer would apply the default limits

  MapF inferred;
  try {
    e.infer(in.scene, inferred);
  } catch (const std::exception& ex) {
    failUnexpected(__FILE__, __LINE__, "Engine::infer on a valid scene", ex);
  }
  checkMap(inferred, "Engine::infer");
  SNGNN2D_FUZZ_CHECK(std::memcmp(inferred.data(), forwarded.data(),
                                 sizeof(float) * static_cast<std::size_t>(kMapCells)) == 0,
                     "Engine::infer and Engine::forward on the same graph differ");
  return 0;
}

// ---- Seeds --------------------------------------------------------------------------------

namespace sngnn2d::fuzz {
namespace {

/// Encodes scenes in the input format above: exact values (raw doubles, raw ids), the room as
/// free points (mode 0), or a room mode with its parameters.
class SceneEncoder {
 public:
  explicit SceneEncoder(std::uint8_t flags = 0) { w_.u8(flags); }

  void number(double v) {
    w_.u8(kSelRaw);
    w_.rawDouble(v);
  }
  void humans(const std::vector<Human>& humans) {
    w_.u8(static_cast<std::uint8_t>(humans.size()));
    for (const Human& h : humans) {
      w_.u8(240);
      w_.i32(h.id);
      number(h.x);
      number(h.y);
      number(h.yaw);
      if (h.vx != 0.0 || h.vy != 0.0) {
        w_.u8(255);
        number(h.vx);
        number(h.vy);
      } else {
        w_.u8(0);
      }
    }
  }
  void objects(const std::vector<Object>& objects) {
    w_.u8(static_cast<std::uint8_t>(objects.size()));
    for (const Object& o : objects) {
      w_.u8(240);
      w_.i32(o.id);
      number(o.x);
      number(o.y);
      number(o.yaw);
    }
  }
  void room(const std::vector<Point2>& room) {
    w_.u8(0);
    w_.u16(static_cast<std::uint16_t>(room.size()));
    for (const Point2& p : room) {
      number(p.x());
      number(p.y());
    }
  }
  /// A room of one of the generated modes 1..7: mode, count, then `params` as numbers.
  void roomMode(int mode, std::uint16_t count, const std::vector<double>& params,
                const std::vector<std::uint8_t>& extra = {}) {
    w_.u8(static_cast<std::uint8_t>(mode));
    w_.u16(count);
    for (double p : params) number(p);
    for (std::uint8_t b : extra) w_.u8(b);
  }
  void links(const std::vector<Interaction>& links) {
    w_.u16(static_cast<std::uint16_t>(links.size()));
    for (const Interaction& i : links) {
      w_.u8(255);
      w_.i32(i.a);
      w_.i32(i.b);
    }
  }
  /// `count` links: the first between a and b, then the previous one again.
  void repeatedLink(EntityId a, EntityId b, std::uint16_t count) {
    w_.u16(count);
    w_.u8(255);
    w_.i32(a);
    w_.i32(b);
    for (std::uint16_t k = 1; k < count; ++k) w_.u8(static_cast<std::uint8_t>(k % 2 ? 130 : 170));
  }
  void rest(std::optional<double> score, const std::string& identifier) {
    if (score) {
      w_.u8(255);
      w_.u8(255);
      number(*score);
    } else {
      w_.u8(0);
    }
    w_.u16(static_cast<std::uint16_t>(identifier.size()));
    for (char c : identifier) w_.u8(static_cast<std::uint8_t>(c));
  }
  void scene(const Scene& s) {
    humans(s.humans);
    objects(s.objects);
    room(s.room);
    links(s.interactions);
    rest(s.score, s.identifier);
  }
  ByteWriter& writer() { return w_; }
  const Bytes& bytes() const { return w_.bytes(); }

 private:
  ByteWriter w_;
};

Bytes encode(const Scene& s, std::uint8_t flags = 0) {
  SceneEncoder e(flags);
  e.scene(s);
  return e.bytes();
}

std::vector<Point2> rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

}  // namespace

int makeSeeds(const std::filesystem::path& dir) {
  int n = 0;
  const auto put = [&](const std::string& name, const Bytes& bytes) {
    writeSeed(dir, name, bytes);
    ++n;
  };
  // Scenes like the examples (robot frame, metres): written for this corpus.
  Scene empty;
  empty.identifier = "empty room";
  empty.room = rectangle(-3.5, -4.0, 4.0, 3.5);
  put("empty_room", encode(empty));

  Scene pair = empty;
  pair.identifier = "pair talking";
  pair.humans = {{1, 2.0, 0.6, -kPi / 2, 0.0, 0.0}, {2, 2.0, -0.6, kPi / 2, 0.0, 0.0}};
  pair.interactions = {{1, 2}, {2, 1}};
  pair.score = 35.0;
  put("pair_talking", encode(pair));

  Scene table = empty;
  table.identifier = "person at a table, one walking";
  table.humans = {{1, 1.5, -1.5, -kPi / 2, 0.0, 0.0}, {3, -1.0, 2.0, 0.3, 0.8, -0.2}};
  table.objects = {{2, 1.5, -2.5, kPi / 2}};
  table.interactions = {{1, 2}};
  put("person_table", encode(table));

  Scene lroom;
  lroom.identifier = "L room";
  lroom.room = {{4.0, 3.5}, {4.0, -3.5}, {-1.0, -3.5}, {-1.0, -1.0}, {-3.0, -1.0}, {-3.0, 3.5}};
  lroom.humans = {
      {1, 2.5, 1.5, kPi, 0.0, 0.0}, {2, 1.2, 1.5, 0.0, 0.0, 0.0}, {5, -1.5, -1.0, 2.4, 0.0, 0.0}};
  lroom.objects = {{6, -2.2, -2.8, -0.8}, {7, 3.9, -3.4, 0.0}};
  lroom.interactions = {{1, 2}, {2, 1}, {5, 6}};
  put("l_room", encode(lroom));

  Scene outside;  // entities beyond the 8 m square (not grounded), a room far bigger than the map
  outside.identifier = "outside the map";
  outside.room = rectangle(-99.0, -99.0, 99.0, 99.0);
  outside.humans = {{1, 4.0, 4.0, 0.0, 0.0, 0.0},
                    {2, -4.0, -4.0, 0.0, 0.0, 0.0},
                    {3, 60.0, -20.0, 1.0, 0.0, 0.0}};
  outside.objects = {{4, 100.0, -100.0, 1e300}};
  outside.interactions = {{3, 4}};
  put("outside_map", encode(outside));

  Scene no_room;
  no_room.humans = {{-2147483647 - 1, 0.0, 0.0, 0.0, 0.0, 0.0},
                    {2147483647, 1e-300, -1e-300, 0.0, 0.0, 0.0}};
  no_room.interactions = {{2147483647, -2147483647 - 1}};
  put("no_room_extreme_ids", encode(no_room));

  // At every maximum of SceneLimits at once: 64 humans, 64 objects, 256 room points on a circle,
  // 512 interactions of one pair.
  {
    SceneEncoder e;
    Scene full;
    for (int k = 0; k < 64; ++k) {
      full.humans.push_back(
          {k + 1, 3.0 * std::cos(k * 0.1), 3.0 * std::sin(k * 0.1), k * 0.2, 0, 0});
      full.objects.push_back({k + 101, -3.5 + k * 0.11, -3.9, -k * 0.2});
    }
    e.humans(full.humans);
    e.objects(full.objects);
    e.roomMode(1, 256, {0.0, 0.0, 99.0, 0.1}, {0});
    e.repeatedLink(1, 101, 512);
    e.rest(100.0, std::string(256, 'x'));
    put("at_every_limit", e.bytes());
  }
  // One beyond each limit.
  {
    SceneEncoder e;
    std::vector<Human> humans;
    for (int k = 0; k < 65; ++k) humans.push_back({k + 1, 0.05 * k, 0.0, 0.0, 0.0, 0.0});
    e.humans(humans);
    e.objects({});
    e.room({});
    e.links({});
    e.rest(std::nullopt, "");
    put("humans_beyond_limit", e.bytes());
  }
  {
    SceneEncoder e;
    e.humans({{1, 0.0, 0.0, 0.0, 0.0, 0.0}, {2, 1.0, 0.0, 0.0, 0.0, 0.0}});
    e.objects({});
    e.room({});
    e.repeatedLink(1, 2, 513);
    e.rest(std::nullopt, "");
    put("links_beyond_limit", e.bytes());
  }
  {
    SceneEncoder e;
    e.humans({});
    e.objects({});
    e.roomMode(1, 257, {0.0, 0.0, 50.0, 0.0}, {1});
    e.links({});
    e.rest(std::nullopt, "");
    put("room_beyond_limit", e.bytes());
  }
  // Degenerate rooms, one per generated mode, and a star with long edges (many wall nodes).
  const std::vector<std::pair<std::string, std::vector<double>>> modes = {
      {"collinear", {-3.0, -3.0, 6.0, 6.0}},        // mode 2: a, d
      {"repeated_point", {1.0, 1.0}},               // mode 3: a
      {"star", {0.0, 0.0, 99.0, 0.0}},              // mode 4: centre, radius, phase
      {"socnav1_closed", {-3.5, -4.0, 3.5, 3.0}},   // mode 5: corners
      {"tiny", {0.5, 0.5}},                         // mode 6: corner
      {"collinear_edges", {-4.0, -4.0, 4.0, 4.0}},  // mode 7: corners
  };
  for (std::size_t m = 0; m < modes.size(); ++m) {
    SceneEncoder e;
    e.humans({{1, 1.0, 1.0, 0.5, 0.0, 0.0}});
    e.objects({});
    const int mode = static_cast<int>(m) + 2;
    std::vector<std::uint8_t> extra;
    if (mode == 2) {  // positions along the line, out of order
      for (int k = 0; k < 16; ++k) {
        const auto t = static_cast<std::uint16_t>((k * 7919) % 16 * 4369);
        extra.push_back(static_cast<std::uint8_t>(t));
        extra.push_back(static_cast<std::uint8_t>(t >> 8));
      }
    }
    if (mode == 4) extra = {0, 126};    // orientation, then step - 1: the star {255 / 127}
    if (mode == 5) extra.assign(9, 1);  // each corner twice, back at the first: a a b b c c d d a
    if (mode == 6) extra = {0xc0, 0x67, 6};  // legs 0.905 / 64 m: area just above 1e-4 m^2
    e.roomMode(mode, mode == 4 ? 255 : mode == 5 ? 9 : 16, modes[m].second, extra);
    e.links({});
    e.rest(std::nullopt, modes[m].first);
    put("room_" + modes[m].first, e.bytes());
  }
  // Invalid numbers, one field at a time.
  const std::vector<std::pair<std::string, double>> bad = {
      {"nan", kNaN}, {"inf", kInf}, {"huge", 1e300}, {"beyond_limit", std::nextafter(100.0, kInf)}};
  for (const auto& [name, v] : bad) {
    Scene s = pair;
    s.humans[0].x = v;
    put("human_x_" + name, encode(s));
    s = pair;
    s.room[2].y() = v;
    put("room_y_" + name, encode(s));
  }
  {
    Scene s = table;
    s.humans[1].vx = 20.0;
    s.humans[1].vy = 0.01;  // just above max_speed_mps
    put("too_fast", encode(s));
    s = table;
    s.objects[0].id = 1;  // an object with a human's id
    put("duplicate_id", encode(s));
    s = table;
    s.interactions.push_back({2, 2});
    put("self_link", encode(s));
    s = table;
    s.score = 100.5;
    put("bad_score", encode(s));
  }
  // Decoded limits tighter than the defaults.
  {
    SceneEncoder e(1);
    ByteWriter& w = e.writer();
    w.u8(2);      // max_humans
    w.u8(1);      // max_objects
    w.u16(4);     // max_room_points
    w.u16(1);     // max_interactions
    w.u16(3277);  // max_abs_coordinate_m ~ 5 m
    e.scene(table);
    put("tight_limits", e.bytes());
  }
  return n;
}

}  // namespace sngnn2d::fuzz
