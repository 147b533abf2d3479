// Model file: round trip, and every corruption the loader must catch with a clear message.
// The raw writer below follows the format as documented in model.hpp, independently of
// saveModelToBytes, so these tests also check that the documentation matches the code.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <string>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d {
namespace {

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

struct RawTensor {
  std::string name;
  std::vector<std::uint32_t> dims;
  std::vector<float> data;
};

std::vector<std::uint8_t> rawFile(const std::string& header, const std::vector<RawTensor>& tensors,
                                  std::uint32_t version = 1, bool fix_crc = true) {
  std::vector<std::uint8_t> out = {'S', 'N', 'G', 'N', 'N', 'M', 'D', 'L'};
  putU32(out, version);
  putU32(out, static_cast<std::uint32_t>(header.size()));
  out.insert(out.end(), header.begin(), header.end());
  putU32(out, static_cast<std::uint32_t>(tensors.size()));
  for (const auto& t : tensors) {
    putU32(out, static_cast<std::uint32_t>(t.name.size()));
    out.insert(out.end(), t.name.begin(), t.name.end());
    putU32(out, static_cast<std::uint32_t>(t.dims.size()));
    for (auto d : t.dims) putU32(out, d);
    for (float v : t.data) {
      std::uint32_t bits;
      std::memcpy(&bits, &v, 4);
      putU32(out, bits);
    }
  }
  putU32(out, fix_crc ? crc32(out.data(), out.size()) : 0u);
  return out;
}

// Splits a saved file back into header text and tensors so tests can alter one thing.
struct Parts {
  std::string header;
  std::vector<RawTensor> tensors;
};
Parts partsOf(const Model& m) {
  const auto bytes = saveModelToBytes(m);
  std::uint32_t hl;
  std::memcpy(&hl, bytes.data() + 12, 4);
  Parts p;
  p.header.assign(reinterpret_cast<const char*>(bytes.data() + 16), hl);
  for (const auto& [name, dims] : Model::expectedTensors(m.header))
    p.tensors.push_back({name, dims, m.tensors.at(name).data});
  return p;
}

std::string loadError(const std::vector<std::uint8_t>& bytes) {
  try {
    loadModelFromBytes(bytes);
  } catch (const ModelFileError& e) {
    return e.what();
  }
  return "";
}

Model smallModel() {
  ArchitectureOptions arch;
  arch.hidden_widths = {8, 8};
  arch.gnn_out_channels = 4;
  arch.num_bases = 2;
  arch.deconv1_channels = 3;
  return initRandomModel(arch, 42);
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(ModelFile, RoundTripThroughAFileIsExact) {
  const Model m = smallModel();
  const auto path = std::filesystem::temp_directory_path() /
                    ("sngnn2d_model_" + std::to_string(::getpid()) + ".model");
  saveModel(m, path);
  const Model back = loadModel(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.header, m.header);
  ASSERT_EQ(back.tensors.size(), m.tensors.size());
  for (const auto& [name, t] : m.tensors) {
    EXPECT_EQ(back.tensors.at(name).dims, t.dims) << name;
    EXPECT_EQ(back.tensors.at(name).data, t.data) << name;
  }
  EXPECT_FALSE(back.header.trained);
}

TEST(ModelFile, DocumentedLayoutIsWhatTheLoaderReads) {
  const Model m = smallModel();
  const Parts p = partsOf(m);
  EXPECT_EQ(rawFile(p.header, p.tensors), saveModelToBytes(m));
}

TEST(ModelFile, EveryTruncationIsRejected) {
  const auto bytes = saveModelToBytes(smallModel());
  for (std::size_t len = 0; len < bytes.size(); len += 1 + len / 16) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(len));
    EXPECT_FALSE(loadError(cut).empty()) << "length " << len;
  }
}

TEST(ModelFile, BitFlipsAreCaughtByTheChecksum) {
  const auto bytes = saveModelToBytes(smallModel());
  for (std::size_t pos = 8; pos < bytes.size(); pos += 97) {
    auto bad = bytes;
    bad[pos] ^= 0x10;
    const std::string err = loadError(bad);
    EXPECT_FALSE(err.empty()) << "flip at " << pos;
  }
  auto bad = bytes;
  bad[bytes.size() / 2] ^= 0x01;
  EXPECT_NE(loadError(bad).find("checksum"), std::string::npos) << loadError(bad);
}

TEST(ModelFile, WrongMagicSaysItIsNotAModelFile) {
  auto bytes = saveModelToBytes(smallModel());
  bytes[0] = 'X';
  EXPECT_NE(loadError(bytes).find("magic"), std::string::npos);
}

TEST(ModelFile, OtherVersionNamesBothVersions) {
  const Parts p = partsOf(smallModel());
  // Versions 1 and 2 are read (2 adds graph schema 3, model.hpp); 3 is not.
  const std::string err = loadError(rawFile(p.header, p.tensors, 3));
  EXPECT_NE(err.find("version 3"), std::string::npos) << err;
  EXPECT_NE(err.find("versions 1 to 2"), std::string::npos) << err;
  // A schema-1 model in a version-2 file loads (the layout is the same).
  EXPECT_EQ(loadError(rawFile(p.header, p.tensors, 2)), "");
}

TEST(ModelFile, HeaderThatIsNotJsonIsRejected) {
  const Parts p = partsOf(smallModel());
  EXPECT_NE(loadError(rawFile("{not json", p.tensors)).find("JSON"), std::string::npos);
}

TEST(ModelFile, MismatchedRelationCountNamesTheField) {
  Parts p = partsOf(smallModel());
  const auto at = p.header.find("\"num_relations\":24");
  ASSERT_NE(at, std::string::npos) << p.header;
  p.header.replace(at, 18, "\"num_relations\":23");
  const std::string err = loadError(rawFile(p.header, p.tensors));
  EXPECT_NE(err.find("num_relations = 23"), std::string::npos) << err;
}

// Integers must be JSON integers in range: a float is refused, never cast (1e300 -> int is
// undefined behaviour; found by tests/fuzz/fuzz_model).
TEST(ModelFile, IntegerFieldsRefuseFloatsAndOutOfRangeValues) {
  Parts p = partsOf(smallModel());
  const auto at = p.header.find("\"num_relations\":24");
  ASSERT_NE(at, std::string::npos) << p.header;
  // value in the file, as the error message quotes it, the reason
  for (const auto& [value, quoted, message] :
       std::vector<std::array<std::string, 3>>{{"1e300", "1e+300", "is not an integer"},
                                               {"24.5", "24.5", "is not an integer"},
                                               {"4294967296", "4294967296", "is not in ["}}) {
    std::string header = p.header;
    header.replace(at, 18, "\"num_relations\":" + value);
    const std::string err = loadError(rawFile(header, p.tensors));
    EXPECT_NE(err.find("'num_relations' = " + quoted), std::string::npos) << err;
    EXPECT_NE(err.find(message), std::string::npos) << err;
  }
}

// A header of thousands of nested arrays is refused while parsing (it overflowed the stack in the
// recursive copies that followed).
TEST(ModelFile, DeeplyNestedHeaderIsRefused) {
  Parts p = partsOf(smallModel());
  const auto at = p.header.find("\"deconvs\":[");
  ASSERT_NE(at, std::string::npos) << p.header;
  p.header.insert(at + 11, std::string(30000, '[') + std::string(30000, ']') + ",");
  const std::string err = loadError(rawFile(p.header, p.tensors));
  EXPECT_NE(err.find("nests deeper than 8 levels"), std::string::npos) << err;
}

// The map must stay in [0, 1] (docs/conventions.md): a 2d model's last activation is a sigmoid.
TEST(ModelFile, LastActivationOtherThanSigmoidIsRefused) {
  Model m = initRandomModel(ArchitectureOptions{}, 7);
  ASSERT_EQ(m.header.kind, ModelKind::Map2D);
  m.header.deconvs.back().activation = Activation::Identity;
  try {
    m.check();
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not sigmoid"), std::string::npos) << e.what();
  }
}

TEST(ModelFile, MissingExtraAndMisshapenTensorsAreNamed) {
  const Parts p = partsOf(smallModel());
  auto missing = p.tensors;
  missing.pop_back();
  EXPECT_NE(loadError(rawFile(p.header, missing)).find("missing"), std::string::npos);
  auto extra = p.tensors;
  extra.push_back({"gnn.99.bias", {1}, {0.0f}});
  EXPECT_NE(loadError(rawFile(p.header, extra)).find("gnn.99.bias"), std::string::npos);
  auto shape = p.tensors;
  shape[0].dims = {shape[0].dims[0], shape[0].dims[2], shape[0].dims[1]};
  const std::string err = loadError(rawFile(p.header, shape));
  EXPECT_NE(err.find("shape"), std::string::npos) << err;
  auto dup = p.tensors;
  dup.push_back(dup[0]);
  EXPECT_NE(loadError(rawFile(p.header, dup)).find("twice"), std::string::npos);
}

TEST(ModelFile, OversizedFieldsAreRefusedBeforeAllocating) {
  const Parts p = partsOf(smallModel());
  // Header length claims 1 GiB.
  auto bytes = rawFile(p.header, p.tensors);
  const std::uint32_t huge = 1u << 30;
  std::memcpy(bytes.data() + 12, &huge, 4);
  EXPECT_NE(loadError(bytes).find("header length"), std::string::npos);
  // A tensor claiming 2^32 elements.
  std::vector<RawTensor> big = {{"gnn.0.basis", {65536, 65536}, {}}};
  EXPECT_NE(loadError(rawFile(p.header, big)).find("elements"), std::string::npos);
}

TEST(ModelFile, NonFiniteWeightsAreRejected) {
  Parts p = partsOf(smallModel());
  p.tensors[1].data[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(loadError(rawFile(p.header, p.tensors)).find("non-finite"), std::string::npos);
}

TEST(ModelFile, MissingFileNamesThePath) {
  try {
    loadModel("/nonexistent/dir/x.model");
    FAIL() << "no error";
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.model"), std::string::npos);
  }
}

TEST(ModelHeader, ArchitectureComesFromTheFile) {
  ArchitectureOptions arch;
  arch.hidden_widths = {5, 6, 7};
  arch.gnn_out_channels = 3;
  const Model m = initRandomModel(arch, 1);
  EXPECT_EQ(m.header.gnn_widths, (std::vector<int>{21, 5, 6, 7, 3}));
  EXPECT_EQ(m.header.outputSize(), 73);
  const Model back = loadModelFromBytes(saveModelToBytes(m));
  EXPECT_EQ(back.header.gnn_widths, m.header.gnn_widths);
}

}  // namespace
}  // namespace sngnn2d
