// The authors' released SNGNN-2D, imported, against their network's maps (issue 15): the pack in
// ../shared/data/authors_sngnn2d (FORMAT.md there) holds the checkpoint, 200 dev scenes and the
// reference maps; every map must come within 1e-5. Skips when the pack is absent. Also: corrupt
// checkpoints and parameter files give errors naming what is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <tuple>
#include <vector>
#if SNGNN2D_HAVE_ZLIB
#include <zlib.h>
#endif

#include "authors_import.hpp"
#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/graph.hpp"
#include "sngnn2d/socnav1.hpp"

namespace sngnn2d {
namespace {

const std::filesystem::path kPack = SNGNN2D_AUTHORS_DIR;

bool havePack() {
  return std::filesystem::exists(kPack / "SNGNN2D.tch") &&
         std::filesystem::exists(kPack / "SNGNN2D.prms") &&
         std::filesystem::exists(kPack / "dev_scenes.jsonl");
}
#define SKIP_WITHOUT_PACK()                                                                        \
  if (!havePack())                                                                                 \
  GTEST_SKIP() << "the authors' pack is absent (" << kPack.string()                                \
               << "; scripts/fetch-authors-sngnn2d.sh fetches the checkpoint, the reference maps " \
                  "come with ../shared)"

// The file name rule of FORMAT.md and `sngnn2d infer`.
std::string fileName(const std::string& identifier) {
  std::string s = identifier;
  for (char& c : s) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '-' || c == '_';
    if (!ok) c = '_';
  }
  return s;
}

// A 73 x 73 '<f4' NumPy v1.0 file, row-major.
std::vector<float> readNpy(const std::filesystem::path& path) {
  const auto bytes = readFileBytes(path);
  if (bytes.size() < 10 || std::memcmp(bytes.data(), "\x93NUMPY\x01\x00", 8) != 0)
    throw std::runtime_error(path.string() + " is not a NumPy v1.0 file");
  const std::size_t header = 10u + (bytes[8] | (bytes[9] << 8));
  const std::string text(bytes.begin() + 10, bytes.begin() + static_cast<std::ptrdiff_t>(header));
  if (text.find("'<f4'") == std::string::npos || text.find("(73, 73)") == std::string::npos ||
      bytes.size() != header + 4u * kMapSize * kMapSize)
    throw std::runtime_error(path.string() + " is not a 73 x 73 float32 map: " + text);
  std::vector<float> out(kMapSize * kMapSize);
  std::memcpy(out.data(), bytes.data() + header, out.size() * 4);
  return out;
}

TEST(AuthorsImport, CheckpointConvertsToAPaperSchemaModel) {
  SKIP_WITHOUT_PACK();
  const Model m = authors::importAuthors(kPack / "SNGNN2D.tch", kPack / "SNGNN2D.prms");
  EXPECT_EQ(m.header.graph_schema, static_cast<int>(GraphSchema::Paper));
  EXPECT_EQ(m.header.num_relations, kNumRelationsPaper);
  EXPECT_EQ(m.header.gnn_widths, (std::vector<int>{21, 25, 23, 22, 21, 20, 19, 18, 17}));
  std::size_t params = 0;
  for (const auto& [name, t] : m.tensors) {
    if (name.find(".coeff") == std::string::npos) params += t.size();
  }
  EXPECT_EQ(params, 116557u);  // FORMAT.md section 2
  // Round trip through the file format (version 2) is exact.
  const auto bytes = saveModelToBytes(m);
  EXPECT_EQ(bytes[8], 2u);
  const Model back = loadModelFromBytes(bytes);
  EXPECT_EQ(back.header, m.header);
  for (const auto& [name, t] : m.tensors) EXPECT_EQ(back.tensor(name).data, t.data) << name;
}

TEST(AuthorsImport, ReproducesTheReferenceMapsWithin1e5) {
  SKIP_WITHOUT_PACK();
  const Engine engine(authors::importAuthors(kPack / "SNGNN2D.tch", kPack / "SNGNN2D.prms"));
  const auto records = readSocNav1File(kPack / "dev_scenes.jsonl");
  ASSERT_EQ(records.size(), 200u);
  double worst = 0.0;
  std::string worst_name;
  int off = 0;
  for (const auto& rec : records) {
    ASSERT_TRUE(rec.scene) << "line " << rec.line_number << ": " << rec.error;
    const std::string name = fileName(rec.scene->identifier);
    const auto ref = readNpy(kPack / "ref_maps" / (name + ".npy"));
    const MapF map = engine.infer(*rec.scene);
    double err = 0.0;
    for (int r = 0; r < kMapSize; ++r)
      for (int c = 0; c < kMapSize; ++c)
        err = std::max(err, std::abs(static_cast<double>(map(r, c)) - ref[r * kMapSize + c]));
    if (err > 1e-5) ++off;
    if (err > worst) {
      worst = err;
      worst_name = name;
    }
  }
  std::cout << "[authors conformance] 200 maps, max abs error " << worst << " (" << worst_name
            << "), " << off << " maps beyond 1e-5\n";
  EXPECT_EQ(off, 0);
  EXPECT_LE(worst, 1e-5);
}

#if SNGNN2D_HAVE_ZLIB
// The arrays of an .npz (a zip of deflated .npy files, as numpy.savez_compressed writes it).
struct NpyArray {
  std::string descr;  // "<f4", "<i4", "|i1"
  std::vector<std::uint8_t> data;
};
std::uint32_t le32(const std::uint8_t* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint16_t le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::map<std::string, NpyArray> readNpz(const std::filesystem::path& path) {
  const auto z = readFileBytes(path);
  std::size_t eocd = z.size() - 22;
  while (eocd > 0 && le32(&z[eocd]) != 0x06054b50u) --eocd;
  std::map<std::string, NpyArray> out;
  std::size_t p = le32(&z[eocd + 16]);
  for (int k = 0, n = le16(&z[eocd + 10]); k < n; ++k) {
    const std::uint16_t method = le16(&z[p + 10]);
    const std::uint32_t csize = le32(&z[p + 20]), usize = le32(&z[p + 24]);
    const std::size_t name_len = le16(&z[p + 28]), local = le32(&z[p + 42]);
    std::string name(reinterpret_cast<const char*>(&z[p + 46]), name_len);
    p += 46 + name_len + le16(&z[p + 30]) + le16(&z[p + 32]);
    const std::size_t data = local + 30 + le16(&z[local + 26]) + le16(&z[local + 28]);
    std::vector<std::uint8_t> raw(usize);
    if (method == 0) {
      std::copy(z.begin() + static_cast<std::ptrdiff_t>(data),
                z.begin() + static_cast<std::ptrdiff_t>(data + usize), raw.begin());
    } else {
      z_stream s{};
      if (inflateInit2(&s, -15) != Z_OK) throw std::runtime_error("inflateInit2");
      s.next_in = const_cast<Bytef*>(&z[data]);
      s.avail_in = csize;
      s.next_out = raw.data();
      s.avail_out = usize;
      const int rc = inflate(&s, Z_FINISH);
      inflateEnd(&s);
      if (rc != Z_STREAM_END) throw std::runtime_error(name + ": inflate failed");
    }
    const std::size_t header = 10u + (raw[8] | (raw[9] << 8));
    const std::string text(raw.begin() + 10, raw.begin() + static_cast<std::ptrdiff_t>(header));
    const std::size_t d = text.find("'descr': '") + 10;
    NpyArray a{text.substr(d, 3), {raw.begin() + static_cast<std::ptrdiff_t>(header), raw.end()}};
    out[name.substr(0, name.size() - 4)] = std::move(a);
  }
  return out;
}

// Our paper graph of the first five scenes against the authors' (graphs_dev_first5.npz): the same
// edges (source, destination, relation, norm) once our node order is mapped onto theirs, and the
// same features. FORMAT.md section 9: a builder that follows section 4 reproduces them exactly.
TEST(AuthorsImport, PaperGraphsAreTheAuthorsGraphs) {
  SKIP_WITHOUT_PACK();
  const Model model = authors::importAuthors(kPack / "SNGNN2D.tch", kPack / "SNGNN2D.prms");
  const GraphBuilder builder(graphGeometryOf(model.header));
  const auto npz = readNpz(kPack / "graphs_dev_first5.npz");
  const auto records = readSocNav1File(kPack / "dev_scenes.jsonl");
  double worst_feature = 0.0;
  int unequal_features = 0;
  for (int k = 0; k < 5; ++k) {
    const Scene& scene = *records[k].scene;
    const Graph g = builder.build(scene);
    // Our node -> the authors': grid and room the same, entities at 324 + id, walls after the
    // largest id.
    std::vector<int> to_theirs(g.num_nodes);
    int max_id = 0;
    for (int n = 0; n <= g.room_node; ++n) to_theirs[n] = n;
    for (int h = 0; h < g.num_humans; ++h) {
      to_theirs[g.first_human + h] = g.room_node + scene.humans[h].id;
      max_id = std::max(max_id, scene.humans[h].id);
    }
    for (int o = 0; o < g.num_objects; ++o) {
      to_theirs[g.first_object + o] = g.room_node + scene.objects[o].id;
      max_id = std::max(max_id, scene.objects[o].id);
    }
    for (int w = 0; w < g.num_walls; ++w)
      to_theirs[g.first_wall + w] = g.room_node + max_id + 1 + w;
    using Edge = std::tuple<int, int, int, float>;
    std::vector<Edge> ours, theirs;
    for (int r = 0; r < static_cast<int>(g.relations.size()); ++r) {
      const RelationEdges& rel = g.relations[r];
      for (std::size_t d = 0; d < rel.dst.size(); ++d)
        for (int e = rel.offsets[d]; e < rel.offsets[d + 1]; ++e)
          ours.emplace_back(to_theirs[rel.src[e]], to_theirs[rel.dst[d]], r, rel.norm[e]);
    }
    std::string p = "s";  // "s<k>_" (built in steps: GCC 12 warns on "s" + to_string wrongly)
    p += std::to_string(k);
    p += '_';
    const NpyArray& src = npz.at(p + "src");
    const NpyArray& dst = npz.at(p + "dst");
    const NpyArray& et = npz.at(p + "etype");
    const NpyArray& nm = npz.at(p + "norm");
    const std::size_t edges = src.data.size() / 4;
    for (std::size_t e = 0; e < edges; ++e) {
      std::int32_t s32, d32;
      float norm;
      std::memcpy(&s32, &src.data[4 * e], 4);
      std::memcpy(&d32, &dst.data[4 * e], 4);
      std::memcpy(&norm, &nm.data[4 * e], 4);
      theirs.emplace_back(s32, d32, static_cast<std::int8_t>(et.data[e]), norm);
    }
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    EXPECT_EQ(ours.size(), theirs.size()) << "scene " << k;
    EXPECT_TRUE(ours == theirs) << "scene " << k << ": the edges differ";
    const NpyArray& feats = npz.at(p + "feats");
    ASSERT_EQ(feats.data.size(), static_cast<std::size_t>(g.num_nodes) * 21 * 4) << "scene " << k;
    for (int n = 0; n < g.num_nodes; ++n) {
      for (int c = 0; c < 21; ++c) {
        float f;
        std::memcpy(&f, &feats.data[(static_cast<std::size_t>(to_theirs[n]) * 21 + c) * 4], 4);
        const float mine = g.features[static_cast<std::size_t>(n) * 21 + c];
        worst_feature = std::max(worst_feature, std::abs(static_cast<double>(mine) - f));
        unequal_features += mine != f;
      }
    }
  }
  std::cout << "[authors graphs] 5 scenes: features max abs difference " << worst_feature << ", "
            << unequal_features << " values not bit-equal\n";
  EXPECT_LE(worst_feature, 1e-6);
}
#endif

// Corrupt input: errors name what is wrong, nothing crashes.
std::string importError(const std::vector<std::uint8_t>& tch,
                        const std::vector<std::uint8_t>& prms) {
  try {
    (void)authors::modelFromAuthors(authors::parseCheckpoint(tch, "checkpoint"),
                                    authors::parseParams(prms, "parameters"));
  } catch (const ModelFileError& e) {
    return e.what();
  }
  return "";
}

TEST(AuthorsImport, CorruptFilesGiveErrorsNamingTheProblem) {
  SKIP_WITHOUT_PACK();
  const auto tch = readFileBytes(kPack / "SNGNN2D.tch");
  const auto prms = readFileBytes(kPack / "SNGNN2D.prms");
  EXPECT_EQ(importError(tch, prms), "");
  // Truncations at many lengths: each an error, never a crash.
  for (std::size_t n : {std::size_t{0}, std::size_t{21}, std::size_t{100}, tch.size() / 2,
                        tch.size() - 23, tch.size() - 1}) {
    const std::vector<std::uint8_t> cut(tch.begin(), tch.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_NE(importError(cut, prms), "") << n;
  }
  for (std::size_t n : {std::size_t{0}, std::size_t{2}, prms.size() / 2, prms.size() - 1}) {
    const std::vector<std::uint8_t> cut(prms.begin(),
                                        prms.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_NE(importError(tch, cut), "") << n;
  }
  // A flipped byte in the weights fails the zip's CRC.
  auto flipped = tch;
  flipped[tch.size() / 2] ^= 0x40;
  EXPECT_NE(importError(flipped, prms).find("CRC"), std::string::npos)
      << importError(flipped, prms);
  // A pickle that names another global is refused, naming the global.
  const std::string evil =
      "\x80\x02"
      "cos\nsystem\n"
      "X\x02\x00\x00\x00ls"
      "\x85R.";
  const std::vector<std::uint8_t> evil_bytes(evil.begin(), evil.end());
  const std::string e = importError(tch, evil_bytes);
  EXPECT_NE(e.find("global 'os.system'"), std::string::npos) << e;
  // Bytes flipped all over the parameter pickle: errors or a valid import, never a crash.
  for (std::size_t k = 0; k < prms.size(); k += 7) {
    auto p = prms;
    p[k] ^= 0xff;
    (void)importError(tch, p);
  }
}

TEST(AuthorsImport, MissingFilesNameThePath) {
  try {
    (void)authors::importAuthors("/nonexistent/SNGNN2D.tch", "/nonexistent/SNGNN2D.prms");
    FAIL() << "no error";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/SNGNN2D.tch"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sngnn2d
