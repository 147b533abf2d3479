// The typed scene graph of SNGNN (paper section III-B) and its builder.
// docs/conventions.md ("The graph") is the reference for node order, features and relations.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sngnn2d/scene.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d {

/// Row-major dynamic float matrix: activations are stored one node per row.
using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Graph schema: which node features the graph carries, so which input a model was trained on.
/// The number is the model header's `graph_schema` (docs/conventions.md, "Node features").
enum class GraphSchema : int {
  Static = 1,   ///< 21 features; no velocities (SocNav1's static scenes; the shipped models)
  Dynamic = 2,  ///< 23 features: the static ones, then each human's robot-frame vx, vy
  Paper = 3,  ///< the authors' graph (gnns4hri/sngnn2d): 21 features, 30 relations (PaperRelation)
};
/// Features per node of the static schema: type one-hot (5) | human (4) | object (4) | room (2) |
/// wall (4) | grid (2).
inline constexpr int kNumFeatures = 21;
/// Features per node of the dynamic schema: the static 21, then human velocity (2).
inline constexpr int kNumFeaturesDynamic = 23;
/// Velocities in features are divided by this [m/s] (dynamic schema): a walker's 0.3 .. 1.5 m/s
/// gives features of the order of the cos / sin of its heading.
inline constexpr double kSpeedScaleMps = 1.0;
/// First column of each feature block.
namespace feature {
inline constexpr int kType = 0;
inline constexpr int kHuman = 5;
inline constexpr int kObject = 9;
inline constexpr int kRoom = 13;
inline constexpr int kWall = 15;
inline constexpr int kGrid = 19;
inline constexpr int kHumanVelocity = 21;  ///< dynamic schema only: vx / u, vy / u
}  // namespace feature

/// Node features of a schema: 21 (static, paper) or 23 (dynamic).
int numFeatures(GraphSchema schema);
/// Relations of a schema: kNumRelations (static, dynamic) or kNumRelationsPaper (paper).
int numRelations(GraphSchema schema);
/// True for the header values this engine builds (1, 2 and 3).
bool isKnownGraphSchema(int value);
/// "static", "dynamic" or "paper".
std::string toString(GraphSchema schema);
/// "static" / "1", "dynamic" / "2" or "paper" / "3". @throws ConfigError naming the value
/// otherwise.
GraphSchema graphSchemaFromString(const std::string& name);
/// "1 (static, 21 node features)": for messages.
std::string describeGraphSchema(int value);

/// Edge types. The numeric value is the model's relation index (docs/conventions.md).
enum class Relation : std::uint8_t {
  HumanToRoom = 0,
  RoomToHuman,
  ObjectToRoom,
  RoomToObject,
  WallToRoom,
  RoomToWall,
  HumanHuman,
  HumanToObject,
  ObjectToHuman,
  HumanToGrid,
  GridToHuman,
  ObjectToGrid,
  GridToObject,
  WallToGrid,
  GridToWall,
  GridSelf,
  GridFromAhead,
  GridFromBehind,
  GridFromLeft,
  GridFromRight,
  GridFromAheadLeft,
  GridFromAheadRight,
  GridFromBehindLeft,
  GridFromBehindRight,
};
inline constexpr int kNumRelations = 24;
/// Relations the 1D (entity-only) graph uses: 0 .. kNumEntityRelations - 1.
inline constexpr int kNumEntityRelations = 9;
/// A lattice relation and the offset (di, dj) of the grid neighbour its message comes from, in
/// the order the layers stack them (the node itself first). The one definition of the lattice
/// shared by the builder, the inference kernels and the trainer.
struct LatticeOffset {
  Relation relation;
  int di;
  int dj;
};
inline constexpr LatticeOffset kLattice[9] = {{Relation::GridSelf, 0, 0},
                                              {Relation::GridFromAhead, -1, 0},
                                              {Relation::GridFromBehind, 1, 0},
                                              {Relation::GridFromLeft, 0, -1},
                                              {Relation::GridFromRight, 0, 1},
                                              {Relation::GridFromAheadLeft, -1, -1},
                                              {Relation::GridFromAheadRight, -1, 1},
                                              {Relation::GridFromBehindLeft, 1, -1},
                                              {Relation::GridFromBehindRight, 1, 1}};
/// The lattice relations are the last ones, from this index on.
inline constexpr int kFirstLatticeRelation = static_cast<int>(Relation::GridSelf);

/// A short name such as "human->room", for printing (schemas 1 and 2).
const char* relationName(int relation);

/// The paper schema's 30 relations (docs/conventions.md, "The paper schema"): the authors' names
/// sorted by code point, which is the order of the first index of their `layers.l.weight`.
/// Entity relations read <source>_<destination>; grid relations name where the destination lies
/// relative to the source cell (u row - 1, d row + 1, le col - 1, ri col + 1). GridToRoom and
/// RoomToGrid exist in the authors' list but no graph has them.
enum class PaperRelation : std::uint8_t {
  RoomSelf = 0,   // L
  ObjectSelf,     // O
  HumanSelf,      // P
  WallSelf,       // W
  GridSelf,       // g_c
  GridDown,       // g_d: (row, col) -> (row + 1, col)
  GridDownLeft,   // g_dle
  GridDownRight,  // g_dri
  GridToRoom,     // g_l (never created)
  GridLeft,       // g_le
  GridToObject,   // g_o
  GridToHuman,    // g_p
  GridRight,      // g_ri
  GridUp,         // g_u
  GridUpLeft,     // g_ule
  GridUpRight,    // g_uri
  GridToWall,     // g_w
  RoomToGrid,     // l_g (never created)
  RoomToObject,   // l_o
  RoomToHuman,    // l_p
  RoomToWall,     // l_w
  ObjectToGrid,   // o_g
  ObjectToRoom,   // o_l, norm 1 / O
  ObjectToHuman,  // o_p
  HumanToGrid,    // p_g
  HumanToRoom,    // p_l, norm 1 / H
  HumanToObject,  // p_o
  HumanToHuman,   // p_p
  WallToGrid,     // w_g
  WallToRoom,     // w_l, norm 1 / Wn
};
inline constexpr int kNumRelationsPaper = 30;
/// The authors' name of a paper relation ("L", "g_dle", "p_l", ...), or "unknown".
const char* paperRelationName(int relation);
/// Relation names of a schema, for printing: relationName() or paperRelationName().
const char* relationName(GraphSchema schema, int relation);

/// Edges of one relation, grouped by destination (compressed sparse rows).
struct RelationEdges {
  std::vector<std::int32_t> dst;      ///< distinct destination nodes, ascending
  std::vector<std::int32_t> offsets;  ///< dst.size() + 1 entries into src / norm
  std::vector<std::int32_t> src;      ///< source node of each edge, grouped by destination
  std::vector<float> norm;            ///< factor multiplying each edge's message
  /// Builder scratch: edges as (dst << 32 | src) before grouping. Empty in a finished graph.
  std::vector<std::uint64_t> pending;
  std::size_t numEdges() const { return src.size(); }
  void clear();
};

/// A built graph. Node order: grid nodes first (row-major i, j; none in the 1D graph), then the
/// room node, then humans, objects and wall segments in scene order.
struct Graph {
  int num_nodes = 0;
  int grid_n = 0;  ///< side of the grid lattice; 0 for the 1D graph
  GraphSchema schema = GraphSchema::Static;
  int num_features = kNumFeatures;  ///< columns of `features`: numFeatures(schema)
  int room_node = -1;
  int first_human = 0, num_humans = 0;
  int first_object = 0, num_objects = 0;
  int first_wall = 0, num_walls = 0;
  std::vector<NodeType> types;
  std::vector<float> features;  ///< num_nodes x num_features, row-major
  /// numRelations(schema) entries: the schema's relation index is the model's.
  std::vector<RelationEdges> relations = std::vector<RelationEdges>(kNumRelations);

  Eigen::Map<const RowMatrixXf> featureMatrix() const {
    return {features.data(), num_nodes, num_features};
  }
  std::size_t numEdges() const;
};

/// What the builder needs to know; set from the model header.
struct GraphGeometry {
  bool with_grid = true;            ///< false: the 1D entity graph
  int grid_n = 18;                  ///< grid lattice side
  double area_m = 8.0;              ///< side of the square the grid covers [m]
  double position_scale_m = 4.0;    ///< positions in features are divided by this [m]
  double count_scale = 10.0;        ///< the room node's human count is divided by this
  double max_wall_segment_m = 4.0;  ///< walls are split into segments no longer than this [m]
  GraphSchema schema = GraphSchema::Static;  ///< which node features to build
};

/// Builds graphs for one geometry. The grid part is made once in the constructor and copied into
/// every graph. Thread-safe: build() is const.
class GraphBuilder {
 public:
  /// @throws ConfigError for a non-positive grid size, area or scale, or an unknown schema.
  explicit GraphBuilder(const GraphGeometry& geometry);

  /// Builds the graph of `scene` into `out`, reusing its storage. The scene is assumed valid
  /// (validateScene); an invalid one gives an unspecified graph but no undefined behaviour.
  void build(const Scene& scene, Graph& out) const;
  Graph build(const Scene& scene) const;

  const GraphGeometry& geometry() const { return geometry_; }
  /// Centre of grid node (i, j) in the robot frame [m].
  Point2 gridNodeCentre(int i, int j) const;
  /// The grid cell (i, j) containing robot-frame point p, or {-1, -1} outside the grid square.
  std::array<int, 2> gridCellOf(const Point2& p) const;
  /// Wall segments (midpoint, inward unit normal) of a room polygon, as the graph has them
  /// (schemas 1 and 2).
  std::vector<std::array<Point2, 2>> wallSegments(const std::vector<Point2>& room) const;

 private:
  void layoutNodes(const Scene& scene, int num_walls, int num_relations, Graph& g) const;
  void buildPaper(const Scene& scene, Graph& g) const;

  GraphGeometry geometry_;
  int num_features_ = kNumFeatures;        // numFeatures(geometry_.schema)
  std::vector<float> grid_features_;       // grid_n^2 x num_features_
  std::vector<RelationEdges> grid_edges_;  // numRelations(schema); only the grid-grid relations
};

}  // namespace sngnn2d
