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
#include <string>
#include <vector>

#include "authors_import.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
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
