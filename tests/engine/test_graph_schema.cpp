// Graph schemas (docs/conventions.md, "Node features"): the static graph of the shipped models
// and the dynamic one with the humans' velocities; the model header's `graph_schema` says which
// one a model reads, files without it are static, and a model that does not fit its schema (or
// names an unknown one) is refused at load with a message naming the file, the schema and the
// widths. No trained model is needed here (the shipped static model is used when present).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d {
namespace {

const std::filesystem::path kStaticModel =
    std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn2d.model";

Scene walkerScene() {
  Scene s;
  s.room = {{-3.5, -3.5}, {4.0, -3.5}, {4.0, 3.5}, {-3.5, 3.5}};
  Human a{1, 1.5, 0.5, M_PI / 2};
  a.vx = 0.2;
  a.vy = 1.2;
  Human b{2, -1.0, -2.0, 0.0};  // standing
  s.humans = {a, b};
  s.objects = {{3, 2.5, -1.5, 0.0}};
  s.interactions = {{2, 3}};
  return s;
}

// The model file's bytes with its JSON header changed by `edit` (length and CRC fixed).
template <typename F>
std::vector<std::uint8_t> editHeader(const std::vector<std::uint8_t>& bytes, F&& edit) {
  std::uint32_t len = 0;
  std::memcpy(&len, bytes.data() + 12, 4);
  nlohmann::json header = nlohmann::json::parse(bytes.begin() + 16, bytes.begin() + 16 + len);
  edit(header);
  const std::string text = header.dump();
  std::vector<std::uint8_t> out(bytes.begin(), bytes.begin() + 12);
  const auto n = static_cast<std::uint32_t>(text.size());
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(n >> (8 * k)));
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), bytes.begin() + 16 + len, bytes.end() - 4);
  const std::uint32_t crc = crc32(out.data(), out.size());
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(crc >> (8 * k)));
  return out;
}

std::filesystem::path writeTemp(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("sngnn2d_schema_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  return path;
}

Model dynamicModel(std::uint64_t seed = 5) {
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Dynamic;
  return initRandomModel(arch, seed);
}

TEST(GraphSchema, NamesAndWidths) {
  EXPECT_EQ(numFeatures(GraphSchema::Static), 21);
  EXPECT_EQ(numFeatures(GraphSchema::Dynamic), 23);
  EXPECT_EQ(graphSchemaFromString("dynamic"), GraphSchema::Dynamic);
  EXPECT_EQ(graphSchemaFromString("1"), GraphSchema::Static);
  EXPECT_EQ(graphSchemaFromString("3"), GraphSchema::Paper);
  EXPECT_THROW(graphSchemaFromString("4"), ConfigError);
  EXPECT_FALSE(isKnownGraphSchema(0));
  EXPECT_TRUE(isKnownGraphSchema(3));
  EXPECT_FALSE(isKnownGraphSchema(4));
  EXPECT_EQ(describeGraphSchema(2), "2 (dynamic, 23 node features)");
}

TEST(GraphSchema, TheDynamicGraphIsTheStaticOnePlusHumanVelocities) {
  GraphGeometry geo;
  const Graph st = GraphBuilder(geo).build(walkerScene());
  geo.schema = GraphSchema::Dynamic;
  const Graph dy = GraphBuilder(geo).build(walkerScene());
  ASSERT_EQ(st.num_features, 21);
  ASSERT_EQ(dy.num_features, 23);
  EXPECT_EQ(dy.schema, GraphSchema::Dynamic);
  ASSERT_EQ(st.num_nodes, dy.num_nodes);
  ASSERT_EQ(st.features.size(), static_cast<std::size_t>(st.num_nodes) * 21);
  for (int v = 0; v < st.num_nodes; ++v) {
    for (int c = 0; c < 21; ++c) {
      ASSERT_EQ(st.features[v * 21 + c], dy.features[v * 23 + c]) << "node " << v << " col " << c;
    }
    const bool human = v >= dy.first_human && v < dy.first_human + dy.num_humans;
    const float vx = dy.features[v * 23 + feature::kHumanVelocity];
    const float vy = dy.features[v * 23 + feature::kHumanVelocity + 1];
    if (!human) {
      EXPECT_EQ(vx, 0.0f) << "node " << v;
      EXPECT_EQ(vy, 0.0f) << "node " << v;
    }
  }
  // Velocities divided by the speed scale, robot frame (x ahead, y left).
  const int walker = dy.first_human;
  EXPECT_FLOAT_EQ(dy.features[walker * 23 + 21], static_cast<float>(0.2 / kSpeedScaleMps));
  EXPECT_FLOAT_EQ(dy.features[walker * 23 + 22], static_cast<float>(1.2 / kSpeedScaleMps));
  EXPECT_EQ(dy.features[(walker + 1) * 23 + 21], 0.0f);  // the standing one
  EXPECT_EQ(dy.featureMatrix().cols(), 23);
  for (int r = 0; r < kNumRelations; ++r) EXPECT_EQ(st.relations[r].src, dy.relations[r].src);
}

TEST(GraphSchema, AHeaderWithoutTheKeyIsStatic) {
  const Model m = initRandomModel({}, 3);
  const auto bytes = saveModelToBytes(m);
  const auto stripped = editHeader(bytes, [](nlohmann::json& h) { h.erase("graph_schema"); });
  const Model back = loadModelFromBytes(stripped);
  EXPECT_EQ(back.header.graph_schema, 1);
  EXPECT_EQ(graphGeometryOf(back.header).schema, GraphSchema::Static);
  EXPECT_EQ(Engine(back).infer(walkerScene()), Engine(m).infer(walkerScene()));
}

TEST(GraphSchema, TheShippedStaticModelLoadsAsBeforeWithOrWithoutTheKey) {
  if (!std::filesystem::exists(kStaticModel)) GTEST_SKIP() << "no model at " << kStaticModel;
  const Model shipped = loadModel(kStaticModel);
  EXPECT_EQ(shipped.header.graph_schema, 1);
  EXPECT_EQ(shipped.header.gnn_widths.front(), 21);
  // Saving it again gives its bytes: nothing in the format changed for static models.
  std::ifstream in(kStaticModel, std::ios::binary);
  const std::vector<std::uint8_t> file((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(saveModelToBytes(shipped), file);
  const auto stripped = editHeader(file, [](nlohmann::json& h) { h.erase("graph_schema"); });
  const Engine a(shipped), b(loadModelFromBytes(stripped));
  // Velocities are ignored by the static schema: a walker gives its standing copy's map.
  Scene standing = walkerScene();
  for (Human& h : standing.humans) h.vx = h.vy = 0.0;
  const MapF map = a.infer(walkerScene());
  EXPECT_EQ(map, b.infer(walkerScene()));
  EXPECT_EQ(map, a.infer(standing));
}

TEST(GraphSchema, ADynamicModelRoundTripsAndReadsVelocities) {
  const Model m = dynamicModel();
  EXPECT_EQ(m.header.graph_schema, 2);
  EXPECT_EQ(m.header.gnn_widths.front(), 23);
  const Model back = loadModelFromBytes(saveModelToBytes(m));
  EXPECT_EQ(back.header, m.header);
  const Engine engine(back);
  EXPECT_EQ(engine.graphBuilder().geometry().schema, GraphSchema::Dynamic);
  Scene standing = walkerScene();
  for (Human& h : standing.humans) h.vx = h.vy = 0.0;
  const MapF moving = engine.infer(walkerScene());
  const MapF still = engine.infer(standing);
  EXPECT_GT((moving - still).cwiseAbs().maxCoeff(), 1e-4f) << "velocities must reach the map";
}

TEST(GraphSchema, AnUnknownSchemaIsRefusedNamingFileSchemaAndWidths) {
  const auto bytes = editHeader(saveModelToBytes(initRandomModel({}, 1)),
                                [](nlohmann::json& h) { h["graph_schema"] = 4; });
  const auto path = writeTemp("unknown.model", bytes);
  try {
    loadModel(path);
    ADD_FAILURE() << "loaded a model of graph schema 4";
  } catch (const ModelFileError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
    EXPECT_NE(m.find("graph_schema = 4 is unknown"), std::string::npos) << m;
    EXPECT_NE(m.find("input width 21"), std::string::npos) << m;
    EXPECT_NE(m.find("1 (static, 21 node features)"), std::string::npos) << m;
    EXPECT_NE(m.find("2 (dynamic, 23 node features)"), std::string::npos) << m;
    EXPECT_NE(m.find("3 (paper, 21 node features)"), std::string::npos) << m;
  }
  std::filesystem::remove(path);
}

TEST(GraphSchema, AnInputWidthThatDoesNotFitTheSchemaIsRefused) {
  // A static model whose header claims the dynamic schema, and a dynamic one claiming static.
  const std::pair<Model, int> cases[] = {{initRandomModel({}, 1), 2}, {dynamicModel(), 1}};
  for (const auto& [model, claimed] : cases) {
    const int width = model.header.gnn_widths.front();
    const int schema = claimed;  // clang 14 cannot capture a structured binding
    const auto bytes =
        editHeader(saveModelToBytes(model), [&](nlohmann::json& h) { h["graph_schema"] = schema; });
    const auto path = writeTemp("mismatch.model", bytes);
    try {
      loadModel(path);
      ADD_FAILURE() << "loaded width " << width << " as schema " << claimed;
    } catch (const ModelFileError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path.string()), std::string::npos) << m;
      EXPECT_NE(m.find("gnn_widths[0] = " + std::to_string(width)), std::string::npos) << m;
      EXPECT_NE(m.find("graph_schema " + describeGraphSchema(claimed)), std::string::npos) << m;
      EXPECT_NE(m.find("needs " + std::to_string(numFeatures(static_cast<GraphSchema>(claimed)))),
                std::string::npos)
          << m;
    }
    std::filesystem::remove(path);
  }
}

TEST(GraphSchema, TheEngineRefusesAGraphOfTheOtherSchema) {
  const Engine dynamic(dynamicModel());
  const Engine stat(initRandomModel({}, 2));
  const Graph static_graph = stat.graphBuilder().build(walkerScene());
  const Graph dynamic_graph = dynamic.graphBuilder().build(walkerScene());
  MapF out;
  EXPECT_NO_THROW(dynamic.forward(dynamic_graph, out));
  EXPECT_NO_THROW(stat.forward(static_graph, out));
  try {
    dynamic.forward(static_graph, out);
    ADD_FAILURE() << "a dynamic model ran a static graph";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("schema 1 (static, 21 node features)"), std::string::npos) << m;
    EXPECT_NE(m.find("expects schema 2 (dynamic, 23 node features)"), std::string::npos) << m;
  }
  EXPECT_THROW(stat.forward(dynamic_graph, out), ConfigError);
}

// ---- Graph schema 3, "paper": the authors' graph (docs/conventions.md, "Graph schema 3"). The
// authors' checkpoint against their maps is tests/tools/test_authors_import.cpp; these are the
// rules one by one, without their data.
namespace paper {

GraphGeometry geometry() {
  GraphGeometry g;
  g.schema = GraphSchema::Paper;
  g.position_scale_m = 5.0;
  g.count_scale = 1.0;
  return g;
}
const RelationEdges& rel(const Graph& g, PaperRelation r) {
  return g.relations[static_cast<int>(r)];
}

TEST(PaperSchema, NamesCountsAndTheLattice) {
  EXPECT_EQ(graphSchemaFromString("paper"), GraphSchema::Paper);
  EXPECT_EQ(graphSchemaFromString("3"), GraphSchema::Paper);
  EXPECT_EQ(numFeatures(GraphSchema::Paper), 21);
  EXPECT_EQ(numRelations(GraphSchema::Paper), 30);
  EXPECT_EQ(numRelations(GraphSchema::Static), kNumRelations);
  EXPECT_STREQ(paperRelationName(0), "L");
  EXPECT_STREQ(paperRelationName(static_cast<int>(PaperRelation::GridDownLeft)), "g_dle");
  EXPECT_STREQ(paperRelationName(29), "w_l");
  const Graph g = GraphBuilder(geometry()).build(Scene{});
  ASSERT_EQ(g.relations.size(), 30u);
  EXPECT_EQ(rel(g, PaperRelation::GridSelf).numEdges(), 324u);
  for (auto r : {PaperRelation::GridRight, PaperRelation::GridLeft, PaperRelation::GridUp,
                 PaperRelation::GridDown})
    EXPECT_EQ(rel(g, r).numEdges(), 306u) << paperRelationName(static_cast<int>(r));
  for (auto r : {PaperRelation::GridUpRight, PaperRelation::GridUpLeft,
                 PaperRelation::GridDownRight, PaperRelation::GridDownLeft})
    EXPECT_EQ(rel(g, r).numEdges(), 289u) << paperRelationName(static_cast<int>(r));
  // g_d sends (row, col) -> (row + 1, col): cell 0's message reaches cell 18.
  const RelationEdges& d = rel(g, PaperRelation::GridDown);
  ASSERT_EQ(d.dst.front(), 18);
  EXPECT_EQ(d.src[d.offsets[0]], 0);
  // The empty scene: the room node with its typed self edge only; no wall, no grounding.
  EXPECT_EQ(g.num_nodes, 325);
  EXPECT_EQ(rel(g, PaperRelation::RoomSelf).numEdges(), 1u);
}

TEST(PaperSchema, GroundingTruncatesTowardZeroAndSumsSharedCells) {
  Scene s;
  // Screen x = -100 y [cm]. y = 4.1 m is screen x = -410 cm, beyond the left edge by less than a
  // cell: int(-410 * 0.0225 + 9) = int(-0.225) = 0, column 0. y = -4.0 m is screen x = 400 cm:
  // int(18) = 18, not grounded.
  s.humans = {{1, 0.0, 4.1, 0.0}, {2, 0.0, -4.0, 0.0}, {3, -0.01, 4.1, 0.5}};
  s.interactions = {{1, 3}, {3, 1}};  // listed twice: both kept
  const Graph g = GraphBuilder(geometry()).build(s);
  const RelationEdges& pg = rel(g, PaperRelation::HumanToGrid);
  ASSERT_EQ(pg.numEdges(), 2u);  // humans 1 and 3, in the same cell
  ASSERT_EQ(pg.dst.size(), 1u);
  // Screen y = -100 x: x = 0 and x = -0.01 (y_s = 1 cm) are both in row int(9.0225) = 9.
  EXPECT_EQ(pg.dst[0], 9 * 18 + 0);
  EXPECT_EQ(pg.norm, (std::vector<float>{1.0f, 1.0f}));  // summed, not averaged
  EXPECT_EQ(rel(g, PaperRelation::GridToHuman).numEdges(), 2u);
  EXPECT_EQ(rel(g, PaperRelation::HumanToHuman).numEdges(), 4u);
  EXPECT_EQ(rel(g, PaperRelation::HumanSelf).numEdges(), 3u);
  const RelationEdges& pl = rel(g, PaperRelation::HumanToRoom);
  ASSERT_EQ(pl.numEdges(), 3u);
  for (float n : pl.norm) EXPECT_EQ(n, 1.0f / 3.0f);
  // Features: x_s / 5 m, -y_s / 5 m, sin t, cos t with t = -yaw; room H, H^2.
  const float* h3 = &g.features[static_cast<std::size_t>(g.first_human + 2) * 21];
  EXPECT_FLOAT_EQ(h3[feature::kHuman + 0], -4.1f / 5.0f);
  EXPECT_FLOAT_EQ(h3[feature::kHuman + 1], -0.01f / 5.0f);
  EXPECT_FLOAT_EQ(h3[feature::kHuman + 2], static_cast<float>(std::sin(-0.5)));
  EXPECT_FLOAT_EQ(h3[feature::kHuman + 3], static_cast<float>(std::cos(0.5)));
  const float* room = &g.features[static_cast<std::size_t>(g.room_node) * 21];
  EXPECT_EQ(room[feature::kRoom + 0], 3.0f);
  EXPECT_EQ(room[feature::kRoom + 1], 9.0f);
}

TEST(PaperSchema, WallPiecesAreGroundedAtTheirMidpointOnly) {
  Scene s;
  // A 4 m x 2 m room: edges of 400 cm give int(1) + 1 = 2 pieces, edges of 200 cm one.
  s.room = {{2.0, 1.0}, {2.0, -3.0}, {0.0, -3.0}, {0.0, 1.0}};
  const Graph g = GraphBuilder(geometry()).build(s);
  EXPECT_EQ(g.num_walls, 2 + 1 + 2 + 1);
  EXPECT_EQ(rel(g, PaperRelation::WallToGrid).numEdges(), 6u);
  EXPECT_EQ(rel(g, PaperRelation::WallSelf).numEdges(), 6u);
  for (float n : rel(g, PaperRelation::WallToRoom).norm) EXPECT_EQ(n, 1.0f / 6.0f);
  // First piece: (2, 1) -> (2, -1), midpoint (2, 0); screen direction d = (-100 dy, -100 dx) =
  // (200, 0): a = atan2(200, 0) = pi / 2.
  const float* w = &g.features[static_cast<std::size_t>(g.first_wall) * 21];
  EXPECT_FLOAT_EQ(w[feature::kWall + 0], 0.0f);
  EXPECT_FLOAT_EQ(w[feature::kWall + 1], 2.0f / 5.0f);
  EXPECT_FLOAT_EQ(w[feature::kWall + 2], 1.0f);
  EXPECT_NEAR(w[feature::kWall + 3], 0.0f, 1e-7f);
}

TEST(PaperSchema, AModelOfSchema3RoundTripsAsFormatVersion2) {
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Paper;
  const Model m = initRandomModel(arch, 7);
  EXPECT_EQ(m.header.num_relations, 30);
  const auto bytes = saveModelToBytes(m);
  EXPECT_EQ(bytes[8], 2u);
  const Model back = loadModelFromBytes(bytes);
  EXPECT_EQ(back.header.graph_schema, 3);
  // The engine runs it on a paper graph (the per-relation path).
  const Engine engine{Model(back)};
  const MapF map = engine.infer(walkerScene());
  EXPECT_TRUE(map.allFinite());
  // A version-1 file cannot hold schema 3: refused on the version.
  auto v1 = bytes;
  v1[8] = 1;
  const std::uint32_t crc = crc32(v1.data(), v1.size() - 4);
  for (int k = 0; k < 4; ++k) v1[v1.size() - 4 + k] = static_cast<std::uint8_t>(crc >> (8 * k));
  try {
    (void)loadModelFromBytes(v1);
    FAIL() << "a version-1 file of schema 3 loaded";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("needs version 2"), std::string::npos) << e.what();
  }
}

TEST(PaperSchema, ShippedModelFilesAreWrittenBackByteForByte) {
  for (const char* name : {"sngnn2d.model", "sngnn1d.model", "sngnn2d-dynamic.model"}) {
    const auto path = std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / name;
    if (!std::filesystem::exists(path)) continue;
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes[8], 1u) << name;
    EXPECT_EQ(saveModelToBytes(loadModelFromBytes(bytes)), bytes) << name;
  }
}

}  // namespace paper

}  // namespace
}  // namespace sngnn2d
