// fuzz_model: the model-file loader (loadModelFromBytes; format in model.hpp) on arbitrary bytes.
//
// Each input is loaded twice: as it is, and with its last four bytes replaced by the CRC-32 of the
// rest (skipped when they already are), so that mutations get past the checksum into the header
// and tensor parsers. Allowed: ModelFileError (the loader's documented error). A bug: any other
// exception, a sanitizer report, an allocation beyond -malloc_limit_mb (the loader must bound
// every size it reads before allocating), a hang, or one of these properties failing for a model
// that loads:
//  - it passes Model::check(); saving it and loading the bytes gives the same model, and saving
//    that gives the same bytes again;
//  - Engine accepts it (a model the loader accepts but the engine refuses is a loader bug), and
//    a small scene runs through it: infer() for a 2d model (a 73 x 73 map), score() for a 1d one,
//    when the forward pass is cheap enough to keep the fuzzer fast.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/scene.hpp"

namespace sngnn2d::fuzz {
namespace {

/// Multiply-adds above which a loaded model is not run (the paper's network: about 3e7 on the
/// scene below; a fuzzed header may ask for far more).
constexpr double kMaxMacs = 6e7;

const Scene& smallScene() {
  static const Scene scene = [] {
    Scene s;
    s.humans = {{1, 1.5, 0.5, -1.5, 0.0, 0.0}, {2, 1.5, -0.5, 1.5, 0.0, 0.0}};
    s.objects = {{3, -2.0, 2.0, 0.0}};
    s.interactions = {{1, 2}, {2, 3}};
    s.room = {{4.0, 4.0}, {-4.0, 4.0}, {-4.0, -4.0}, {4.0, -4.0}};
    return s;
  }();
  return scene;
}

std::optional<Model> load(const Bytes& bytes) {
  try {
    return loadModelFromBytes(bytes);
  } catch (const ModelFileError& e) {
    note(e.what());
    SNGNN2D_FUZZ_CHECK(std::string(e.what()).rfind("loadModel: ", 0) == 0, e.what());
    return std::nullopt;
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "loadModelFromBytes", e);
  }
}

bool sameTensors(const Model& a, const Model& b) {
  if (a.tensors.size() != b.tensors.size()) return false;
  for (const auto& [name, t] : a.tensors) {
    const auto it = b.tensors.find(name);
    if (it == b.tensors.end() || it->second.dims != t.dims ||
        it->second.data.size() != t.data.size() ||
        std::memcmp(it->second.data.data(), t.data.data(), t.data.size() * sizeof(float)) != 0) {
      return false;
    }
  }
  return true;
}

void checkLoaded(Model model) {
  try {
    model.check();
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "Model::check on a loaded model", e);
  }
  Bytes saved;
  std::optional<Model> again;
  try {
    saved = saveModelToBytes(model);
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "saveModelToBytes on a loaded model", e);
  }
  again = load(saved);
  SNGNN2D_FUZZ_CHECK(again.has_value(), "a saved model does not load again");
  SNGNN2D_FUZZ_CHECK(again->header == model.header, "the header changed through save and load");
  SNGNN2D_FUZZ_CHECK(sameTensors(*again, model), "the tensors changed through save and load");
  SNGNN2D_FUZZ_CHECK(saveModelToBytes(*again) == saved, "saving is not deterministic");

  note("loaded: " + toString(model.header.kind) + " model '" + model.header.name + "', " +
       std::to_string(model.tensors.size()) + " tensors");
  const bool is2d = model.header.kind == ModelKind::Map2D;
  try {
    const Engine engine(std::move(model));
    if (engine.multiplyAdds(smallScene()) > kMaxMacs) return;
    if (is2d) {
      const MapF map = engine.infer(smallScene());
      SNGNN2D_FUZZ_CHECK(map.rows() == kMapSize && map.cols() == kMapSize, "map size");
    } else {
      engine.score(smallScene());
    }
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "Engine on a model the loader accepted", e);
  }
}

void loadAndCheck(const Bytes& bytes) {
  if (std::optional<Model> model = load(bytes)) checkLoaded(std::move(*model));
}

/// `bytes` with its last four bytes set to the CRC-32 of the others (the file's checksum).
bool fixChecksum(Bytes& bytes) {
  if (bytes.size() < 4) return false;
  const std::size_t body = bytes.size() - 4;
  const std::uint32_t crc = crc32(bytes.data(), body);
  bool changed = false;
  for (int k = 0; k < 4; ++k) {
    const auto b = static_cast<std::uint8_t>(crc >> (8 * k));
    changed = changed || bytes[body + k] != b;
    bytes[body + k] = b;
  }
  return changed;
}

}  // namespace
}  // namespace sngnn2d::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sngnn2d::fuzz;
  Bytes bytes(data, data + size);
  loadAndCheck(bytes);
  if (fixChecksum(bytes)) loadAndCheck(bytes);
  return 0;
}

// ---- Seeds --------------------------------------------------------------------------------

namespace sngnn2d::fuzz {
namespace {

void putU32(Bytes& out, std::size_t offset, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out[offset + k] = static_cast<std::uint8_t>(v >> (8 * k));
}
std::uint32_t getU32(const Bytes& in, std::size_t offset) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | in[offset + k];
  return v;
}

/// A file with the header text replaced by `header` (the tensors of `file` kept), CRC fixed.
Bytes withHeader(const Bytes& file, const std::string& header) {
  const std::size_t rest = 16 + getU32(file, 12);  // the tensors and the checksum start here
  // Sized once and filled by copy (g++ 12 warns falsely on vector::insert of a string range).
  Bytes out(16 + header.size() + (file.size() - rest));
  std::copy(file.begin(), file.begin() + 16, out.begin());
  std::copy(header.begin(), header.end(), out.begin() + 16);
  std::copy(file.begin() + static_cast<std::ptrdiff_t>(rest), file.end(),
            out.begin() + 16 + static_cast<std::ptrdiff_t>(header.size()));
  putU32(out, 12, static_cast<std::uint32_t>(header.size()));
  fixChecksum(out);
  return out;
}

std::string headerOf(const Bytes& file) {
  const std::uint32_t len = getU32(file, 12);
  return std::string(file.begin() + 16, file.begin() + 16 + len);
}

/// `text` with the first `from` replaced by `to` (which must occur).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("makeSeeds: no '" + from + "' in header");
  return text.replace(at, from.size(), to);
}

}  // namespace

int makeSeeds(const std::filesystem::path& dir) {
  int n = 0;
  const auto put = [&](const std::string& name, const Bytes& bytes) {
    writeSeed(dir, name + ".model", bytes);
    ++n;
  };
  // Small valid models (the paper's architecture is 150 KB; these are about 1-3 KB).
  ArchitectureOptions tiny2d;
  tiny2d.hidden_widths = {2};
  tiny2d.gnn_out_channels = 1;
  tiny2d.num_bases = 1;
  tiny2d.deconv1_channels = 1;
  const Bytes m2d = saveModelToBytes(initRandomModel(tiny2d, 1));
  put("valid_2d_tiny", m2d);

  ArchitectureOptions small2d;
  small2d.hidden_widths = {3, 3};
  small2d.gnn_out_channels = 2;
  small2d.num_bases = 2;
  small2d.deconv1_channels = 2;
  small2d.hidden_activation = Activation::Tanh;
  small2d.gnn_output_activation = Activation::LeakyRelu;
  put("valid_2d_small", saveModelToBytes(initRandomModel(small2d, 2)));

  ArchitectureOptions tiny1d;
  tiny1d.kind = ModelKind::Score1D;
  tiny1d.hidden_widths = {2};
  tiny1d.num_bases = 1;
  tiny1d.hidden_activation = Activation::Relu;
  const Bytes m1d = saveModelToBytes(initRandomModel(tiny1d, 3));
  put("valid_1d_tiny", m1d);

  // Truncated: inside the fixed fields, the header, the tensors, the checksum.
  const std::uint32_t header_len = getU32(m2d, 12);
  for (const std::size_t cut :
       {std::size_t{0}, std::size_t{7}, std::size_t{15}, std::size_t{16 + header_len / 2},
        std::size_t{20 + header_len}, m2d.size() / 2 + 3, m2d.size() - 1}) {
    put("truncated_" + std::to_string(cut), Bytes(m2d.begin(), m2d.begin() + cut));
  }
  // Bit flips with the checksum left wrong (rejected early) in the magic, version and tensor data.
  {
    Bytes b = m2d;
    b[3] ^= 0x20;
    put("flip_magic", b);
    b = m2d;
    b[8] ^= 0x02;
    put("flip_version", b);
    b = m2d;
    b[b.size() - 20] ^= 0x01;
    put("flip_data_bad_crc", b);
  }
  // Header length fields beyond the limit, beyond the file, zero.
  for (const std::uint32_t len : {0xffffffffu, kMaxModelHeaderBytes + 1, kMaxModelHeaderBytes,
                                  static_cast<std::uint32_t>(m2d.size()), 0u}) {
    Bytes b = m2d;
    putU32(b, 12, len);
    fixChecksum(b);
    put("header_length_" + std::to_string(len), b);
  }
  // Header JSON variants (checksum fixed): wrong types, absurd sizes, out-of-range numbers.
  const std::string h = headerOf(m2d);
  std::string many_widths = "\"gnn_widths\":[21";  // 72 widths: beyond the 64 layers allowed
  for (int k = 0; k < 70; ++k) many_widths += ",2";
  many_widths += ",1]";
  const std::vector<std::pair<std::string, std::string>> headers = {
      {"not_json", "{\"kind\": \"2d\", "},
      {"not_object", "[1, 2, 3]"},
      {"kind_3d", replaced(h, "\"kind\":\"2d\"", "\"kind\":\"3d\"")},
      {"kind_1d_with_deconvs", replaced(h, "\"kind\":\"2d\"", "\"kind\":\"1d\"")},
      {"widths_huge", replaced(h, "\"gnn_widths\":[21,2,1]", "\"gnn_widths\":[21,4096,4096,1]")},
      {"widths_negative", replaced(h, "\"gnn_widths\":[21,2,1]", "\"gnn_widths\":[21,-2,1]")},
      {"widths_float", replaced(h, "\"gnn_widths\":[21,2,1]", "\"gnn_widths\":[21.0,2.5,1]")},
      {"widths_many", replaced(h, "\"gnn_widths\":[21,2,1]", many_widths)},
      {"grid_n_big", replaced(h, "\"grid_n\":18", "\"grid_n\":2147483647")},
      {"grid_n_float_huge", replaced(h, "\"grid_n\":18", "\"grid_n\":1e300")},
      {"bases_huge", replaced(h, "\"num_bases\":1", "\"num_bases\":1000000000")},
      {"relations_wrong", replaced(h, "\"num_relations\":24", "\"num_relations\":25")},
      {"seed_negative", replaced(h, "\"seed\":1", "\"seed\":-1")},
      {"area_nan_text", replaced(h, "\"area_m\":8.0", "\"area_m\":NaN")},
      {"area_zero", replaced(h, "\"area_m\":8.0", "\"area_m\":0.0")},
      {"scale_negative", replaced(h, "\"position_scale_m\":4.0", "\"position_scale_m\":-4.0")},
      {"activation_unknown",
       replaced(h, "\"hidden_activation\":\"elu\"", "\"hidden_activation\":\"swish\"")},
      {"last_activation_identity",
       replaced(h, "\"activation\":\"sigmoid\"", "\"activation\":\"identity\"")},
      {"deconv_not_object", replaced(h, "\"deconvs\":[", "\"deconvs\":[7,")},
      {"deconv_kernel_huge", replaced(h, "\"kernel\":5", "\"kernel\":100000")},
      {"metadata_number", replaced(h, "\"metadata\":{", "\"metadata\":{\"n\":5,")},
      {"missing_kind", replaced(h, "\"kind\":\"2d\",", "")},
      {"duplicate_key", replaced(h, "{", "{\"grid_n\":3,")},
      {"nested_deep",
       replaced(h, "\"metadata\":{",
                "\"metadata\":{\"deep\":" + std::string(400, '[') + std::string(400, ']') + ",")},
  };
  for (const auto& [name, text] : headers) put("header_" + name, withHeader(m2d, text));

  // Tensor section: an absurd element count, a count of tensors beyond the limit, a NaN value,
  // a renamed tensor (checksum fixed each time). Offsets from the format in model.hpp.
  {
    const std::size_t count_at = 16 + header_len;
    const std::size_t first = count_at + 4;  // first tensor: name length, name, rank, dims
    const std::uint32_t name_len = getU32(m2d, first);
    const std::size_t rank_at = first + 4 + name_len;
    const std::size_t dims_at = rank_at + 4;
    Bytes b = m2d;
    putU32(b, dims_at, 0xffffffffu);
    fixChecksum(b);
    put("tensor_dim_huge", b);
    b = m2d;
    putU32(b, dims_at, 4096);
    putU32(b, dims_at + 4, 4096);
    fixChecksum(b);
    put("tensor_16m_elements_no_data", b);
    b = m2d;
    putU32(b, rank_at, 5);
    fixChecksum(b);
    put("tensor_rank_5", b);
    b = m2d;
    putU32(b, count_at, kMaxModelTensors + 1);
    fixChecksum(b);
    put("tensor_count_huge", b);
    b = m2d;
    putU32(b, first, 0x7fffffffu);
    fixChecksum(b);
    put("tensor_name_huge", b);
    b = m2d;
    const std::uint32_t rank = getU32(m2d, rank_at);
    putU32(b, dims_at + 4 * rank, 0x7fc00000u);  // the first value: a NaN
    fixChecksum(b);
    put("tensor_nan", b);
    b = m2d;
    b[first + 4] = 'G';  // "gnn.0.basis" -> "Gnn.0.basis"
    fixChecksum(b);
    put("tensor_renamed", b);
    b = m2d;
    b.insert(b.end() - 4, {0, 0, 0, 0});
    fixChecksum(b);
    put("trailing_bytes", b);
  }
  return n;
}

}  // namespace sngnn2d::fuzz
