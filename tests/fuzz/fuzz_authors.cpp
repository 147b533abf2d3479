// fuzz_authors: the importer of the authors' checkpoint (tools/authors_import.hpp) on arbitrary
// bytes. The first byte chooses the reader: even, the rest is a checkpoint (a stored zip with a
// protocol-2 pickle; one that parses is also converted); odd, a parameter file (a protocol-4
// pickle). Allowed: ModelFileError, the importer's one documented error. A bug: any other
// exception, a sanitizer report, a leak, a hang, or an allocation beyond -malloc_limit_mb.
// The seeds are synthetic (the authors' files are GPL-3.0 and never committed): a minimal
// state_dict of one tensor, a parameter dict with a numpy float64, and a pickle naming a foreign
// global.
#include <cstdint>
#include <exception>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "authors_import.hpp"
#include "fuzz_common.hpp"
#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::fuzz {
namespace {

void run(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::vector<std::uint8_t> rest(data + 1, data + size);
  try {
    if (data[0] % 2 == 0) {
      const authors::Checkpoint ck = authors::parseCheckpoint(rest, "fuzz checkpoint");
      authors::Params p;
      p.net = "rgcn";
      p.gnn_layers = 1;
      p.cnn_layers = 2;
      p.num_feats = 21;
      p.num_hidden = {17};
      p.grid_width = 18;
      p.image_width = 73;
      p.num_rels = 30;
      (void)authors::modelFromAuthors(ck, p);
      note("converted");
    } else {
      (void)authors::parseParams(rest, "fuzz parameters");
      note("parameters parsed");
    }
  } catch (const ModelFileError& e) {
    note(std::string("refused: ") + e.what());
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "the importer", e);
  }
}

// Seed writers.
void put(Bytes& b, const std::string& s) {
  b.insert(b.end(), s.begin(), s.end());
}
void u16(Bytes& b, std::uint32_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void u32(Bytes& b, std::uint32_t v) {
  u16(b, v & 0xffffu);
  u16(b, v >> 16);
}
// Concatenation by appending (GCC 12 warns wrongly on chains of "..." + std::string).
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) out.append(p);
  return out;
}
// BINUNICODE
std::string str(const std::string& s) {
  Bytes b;
  u32(b, static_cast<std::uint32_t>(s.size()));
  return cat({"X", std::string_view(reinterpret_cast<const char*>(b.data()), b.size()), s});
}

// A zip of stored entries, as torch.save writes (without its alignment padding).
Bytes storedZip(const std::vector<std::pair<std::string, Bytes>>& entries) {
  Bytes z, cd;
  for (const auto& [name, data] : entries) {
    const std::uint32_t crc = crc32(data.data(), data.size());
    const auto local = static_cast<std::uint32_t>(z.size());
    u32(z, 0x04034b50u);
    u16(z, 20), u16(z, 0), u16(z, 0), u16(z, 0), u16(z, 0);
    u32(z, crc), u32(z, static_cast<std::uint32_t>(data.size()));
    u32(z, static_cast<std::uint32_t>(data.size()));
    u16(z, static_cast<std::uint32_t>(name.size())), u16(z, 0);
    put(z, name);
    z.insert(z.end(), data.begin(), data.end());
    u32(cd, 0x02014b50u);
    u16(cd, 20), u16(cd, 20), u16(cd, 0), u16(cd, 0), u16(cd, 0), u16(cd, 0);
    u32(cd, crc), u32(cd, static_cast<std::uint32_t>(data.size()));
    u32(cd, static_cast<std::uint32_t>(data.size()));
    u16(cd, static_cast<std::uint32_t>(name.size())), u16(cd, 0), u16(cd, 0), u16(cd, 0);
    u16(cd, 0), u32(cd, 0), u32(cd, local);
    put(cd, name);
  }
  const auto cd_offset = static_cast<std::uint32_t>(z.size());
  z.insert(z.end(), cd.begin(), cd.end());
  u32(z, 0x06054b50u);
  u16(z, 0), u16(z, 0), u16(z, static_cast<std::uint32_t>(entries.size()));
  u16(z, static_cast<std::uint32_t>(entries.size()));
  u32(z, static_cast<std::uint32_t>(cd.size())), u32(z, cd_offset), u16(z, 0);
  return z;
}

}  // namespace

int makeSeeds(const std::filesystem::path& dir) {
  using namespace std::string_view_literals;
  // OrderedDict{'layers.0.h_bias': tensor of 2 float32 from storage '0'}.
  const std::string tensor = cat(
      {"ctorch._utils\n_rebuild_tensor_v2\n((", str("storage"), "ctorch\nFloatStorage\n", str("0"),
       str("cpu"), "K\x02tQK\x00K\x02\x85K\x01\x85\x89"sv, "ccollections\nOrderedDict\n)RtR"});
  const std::string pkl = cat({"\x80\x02", "ccollections\nOrderedDict\nq\x00)Rq\x01("sv,
                               str("layers.0.h_bias"), tensor, "u."});
  const Bytes floats = {0, 0, 0x80, 0x3f, 0, 0, 0, 0x40};  // 1.0f, 2.0f
  Bytes ck{0};
  const Bytes zip =
      storedZip({{"archive/data.pkl", Bytes(pkl.begin(), pkl.end())}, {"archive/data/0", floats}});
  ck.insert(ck.end(), zip.begin(), zip.end());
  writeSeed(dir, "checkpoint_one_tensor.bin", ck);
  Bytes cut(ck.begin(), ck.begin() + static_cast<std::ptrdiff_t>(ck.size() / 2));
  writeSeed(dir, "checkpoint_truncated.bin", cut);

  // {'net': 'rgcn', 'gnn_layers': 8, 'num_hidden': [25, 17], 'dev_loss': numpy.float64(0.5)}.
  const std::string scalar = cat({"\x8c\x15numpy.core.multiarray\x8c\x06scalar\x93",
                                  "\x8c\x05numpy\x8c\x05", "dtype\x93\x8c\x02", "f8\x89\x88\x87R",
                                  "(K\x03\x8c\x01<NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK\x00tb"sv,
                                  "C\x08", "\x00\x00\x00\x00\x00\x00\xe0\x3f"sv, "\x86R"});
  const std::string prms =
      cat({"\x80\x04\x95\x00\x00\x00\x00\x00\x00\x00\x00}\x94("sv,
           "\x8c\x03net\x8c\x04rgcn\x8c\x0agnn_layersK\x08", "\x8c\x0anum_hidden](K\x19K\x11",
           "e\x8c\x08", "dev_loss", scalar, "u."});
  writeSeed(dir, "params_small.bin", cat({"\x01", prms}));
  // A global no state_dict or parameter file names: refused before anything happens.
  writeSeed(dir, "params_foreign_global.bin",
            cat({"\x01\x80\x02", "cos\nsystem\n", str("ls"), "\x85R."}));
  writeSeed(dir, "checkpoint_not_a_zip.bin", cat({"\x00PK\x03\x04"sv}));
  return 5;
}

}  // namespace sngnn2d::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sngnn2d::fuzz::run(data, size);
  return 0;
}
