// Import of the authors' checkpoint: a stored-zip reader, a restricted unpickler and the mapping
// of the state_dict onto this project's model tensors. See authors_import.hpp.
#include "authors_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <utility>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/graph.hpp"

namespace sngnn2d::authors {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& message) {
  throw ModelFileError(what + ": " + message);
}

// ---------------------------------------------------------------------------------------------
// Zip, stored entries only (PyTorch writes them uncompressed).

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint16_t le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

struct ZipEntry {
  std::size_t offset = 0;  // of the data in the file
  std::size_t size = 0;
};

std::map<std::string, ZipEntry> readZip(const std::vector<std::uint8_t>& z,
                                        const std::string& what) {
  constexpr std::size_t kEocd = 22;
  if (z.size() < kEocd) fail(what, "file of " + std::to_string(z.size()) + " bytes is not a zip");
  std::size_t eocd = std::string::npos;
  const std::size_t lowest = z.size() >= kEocd + 65535 ? z.size() - kEocd - 65535 : 0;
  for (std::size_t p = z.size() - kEocd + 1; p-- > lowest;) {
    if (le32(&z[p]) == 0x06054b50u) {
      eocd = p;
      break;
    }
  }
  if (eocd == std::string::npos) {
    fail(what,
         "no zip end-of-central-directory record: not a PyTorch zip checkpoint (a legacy "
         "torch.save file or a corrupt download?)");
  }
  const std::size_t count = le16(&z[eocd + 10]);
  const std::size_t cd_size = le32(&z[eocd + 12]);
  const std::size_t cd_offset = le32(&z[eocd + 16]);
  if (cd_offset > eocd || cd_size > eocd - cd_offset) {
    fail(what, "zip central directory (offset " + std::to_string(cd_offset) + ", " +
                   std::to_string(cd_size) + " bytes) lies outside the file");
  }
  std::map<std::string, ZipEntry> entries;
  std::size_t p = cd_offset;
  const std::size_t cd_end = cd_offset + cd_size;
  for (std::size_t k = 0; k < count; ++k) {
    if (cd_end - p < 46 || le32(&z[p]) != 0x02014b50u)
      fail(what, "zip central directory entry " + std::to_string(k) + " is corrupt");
    const std::uint16_t method = le16(&z[p + 10]);
    const std::uint32_t crc = le32(&z[p + 16]);
    const std::uint32_t csize = le32(&z[p + 20]);
    const std::uint32_t usize = le32(&z[p + 24]);
    const std::size_t name_len = le16(&z[p + 28]);
    const std::size_t extra_len = le16(&z[p + 30]);
    const std::size_t comment_len = le16(&z[p + 32]);
    const std::size_t local = le32(&z[p + 42]);
    if (cd_end - p - 46 < name_len + extra_len + comment_len)
      fail(what, "zip central directory entry " + std::to_string(k) + " runs past the directory");
    const std::string name(reinterpret_cast<const char*>(&z[p + 46]), name_len);
    p += 46 + name_len + extra_len + comment_len;
    if (method != 0) {
      fail(what, "zip entry '" + name + "' is compressed (method " + std::to_string(method) +
                     "); PyTorch stores its entries uncompressed");
    }
    if (csize == 0xffffffffu || usize == 0xffffffffu || local == 0xffffffffu)
      fail(what, "zip entry '" + name + "' uses zip64, which this reader does not read");
    if (csize != usize) {
      fail(what, "zip entry '" + name + "' is stored but its sizes differ (" +
                     std::to_string(csize) + " and " + std::to_string(usize) + ")");
    }
    if (local > cd_offset || cd_offset - local < 30 || le32(&z[local]) != 0x04034b50u)
      fail(what, "zip entry '" + name + "': local header missing or corrupt");
    const std::size_t data = local + 30 + le16(&z[local + 26]) + le16(&z[local + 28]);
    if (data > cd_offset || cd_offset - data < usize)
      fail(what, "zip entry '" + name + "' (" + std::to_string(usize) + " bytes) is truncated");
    if (crc32(&z[data], usize) != crc) {
      fail(what, "zip entry '" + name + "' fails its CRC-32 check: the file is corrupt");
    }
    if (!entries.emplace(name, ZipEntry{data, usize}).second)
      fail(what, "zip entry '" + name + "' appears twice");
  }
  return entries;
}

// ---------------------------------------------------------------------------------------------
// A restricted unpickler. Values are inert data; the only "calls" are the few REDUCEs below.

struct Value;
using Ptr = std::shared_ptr<Value>;

enum class Kind {
  None,
  Bool,
  Int,
  Float,
  Str,
  Bytes,
  Tuple,
  List,
  Dict,
  Global,
  Storage,
  Tensor,
  Dtype
};

struct Value {
  Kind kind = Kind::None;
  bool b = false;
  std::int64_t i = 0;
  double f = 0.0;
  std::string s;                          // Str, Bytes, Global ("module.name"), Storage key
  std::vector<Ptr> items;                 // Tuple, List
  std::vector<std::pair<Ptr, Ptr>> dict;  // Dict
  CheckpointTensor tensor;                // Storage (values, dims = {numel}), Tensor
  int depth = 1;                          // nesting, bounded so destruction cannot overflow
};

constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxMemo = 1u << 20;
constexpr std::size_t kMaxStack = 1u << 20;

const char* kindName(Kind k) {
  switch (k) {
    case Kind::None:
      return "None";
    case Kind::Bool:
      return "bool";
    case Kind::Int:
      return "int";
    case Kind::Float:
      return "float";
    case Kind::Str:
      return "str";
    case Kind::Bytes:
      return "bytes";
    case Kind::Tuple:
      return "tuple";
    case Kind::List:
      return "list";
    case Kind::Dict:
      return "dict";
    case Kind::Global:
      return "global";
    case Kind::Storage:
      return "storage";
    case Kind::Tensor:
      return "tensor";
    case Kind::Dtype:
      return "numpy.dtype";
  }
  return "?";
}

Ptr make(Kind k) {
  auto v = std::make_shared<Value>();
  v->kind = k;
  return v;
}

// The globals each file may name; anything else is refused.
enum class Allowed { Checkpoint, Params };

class Unpickler {
 public:
  using PersistentLoad = Ptr (*)(const Value& pid, const void* ctx, const std::string& what);

  Unpickler(const std::uint8_t* data, std::size_t size, std::string what, Allowed allowed,
            PersistentLoad persistent = nullptr, const void* ctx = nullptr)
      : p_(data),
        end_(data + size),
        what_(std::move(what)),
        allowed_(allowed),
        persistent_(persistent),
        ctx_(ctx) {}

  Ptr load() {
    while (true) {
      if (p_ >= end_) error("ends without STOP");
      const std::uint8_t op = *p_++;
      switch (op) {
        case 0x80:
          take(1);
          break;  // PROTO
        case 0x95:
          take(8);
          break;     // FRAME
        case '.': {  // STOP
          if (stack_.size() != 1 || !marks_.empty())
            error("STOP with a stack of " + std::to_string(stack_.size()));
          return stack_.back();
        }
        case '(':
          marks_.push_back(stack_.size());
          break;
        case ')':
          push(make(Kind::Tuple));
          break;
        case 't':
          push(tupleOf(popMark()));
          break;
        case 0x85:
        case 0x86:
        case 0x87: {
          const std::size_t n = op - 0x84u;
          if (stackAboveMark() < n) error("TUPLE" + std::to_string(n) + " on a short stack");
          std::vector<Ptr> items(stack_.end() - static_cast<std::ptrdiff_t>(n), stack_.end());
          stack_.resize(stack_.size() - n);
          push(tupleOf(std::move(items)));
          break;
        }
        case ']':
          push(make(Kind::List));
          break;
        case '}':
          push(make(Kind::Dict));
          break;
        case 'a': {
          Ptr v = pop();
          appendTo(top(), {v});
          break;
        }
        case 'e': {
          auto items = popMark();
          appendTo(top(), std::move(items));
          break;
        }
        case 's': {
          Ptr v = pop();
          Ptr k = pop();
          setItems(top(), {k, v});
          break;
        }
        case 'u': {
          auto items = popMark();
          setItems(top(), std::move(items));
          break;
        }
        case 'q':
          memoPut(take(1)[0]);
          break;
        case 'r':
          memoPut(le32(take(4)));
          break;
        case 0x94:
          memoPut(memo_.size());
          break;
        case 'h':
          push(memoGet(take(1)[0]));
          break;
        case 'j':
          push(memoGet(le32(take(4))));
          break;
        case 'J':
          pushInt(static_cast<std::int32_t>(le32(take(4))));
          break;
        case 'K':
          pushInt(take(1)[0]);
          break;
        case 'M':
          pushInt(le16(take(2)));
          break;
        case 0x8a: {  // LONG1: little-endian two's complement of n <= 8 bytes
          const std::size_t n = take(1)[0];
          if (n > 8) error("LONG1 of " + std::to_string(n) + " bytes");
          const std::uint8_t* b = take(n);
          std::uint64_t u = 0;
          for (std::size_t k = 0; k < n; ++k) u |= static_cast<std::uint64_t>(b[k]) << (8 * k);
          if (n > 0 && n < 8 && (b[n - 1] & 0x80)) u |= ~std::uint64_t{0} << (8 * n);
          pushInt(static_cast<std::int64_t>(u));
          break;
        }
        case 'N':
          push(make(Kind::None));
          break;
        case 0x88:
        case 0x89: {
          Ptr v = make(Kind::Bool);
          v->b = op == 0x88;
          push(v);
          break;
        }
        case 'G': {  // BINFLOAT: big-endian double
          const std::uint8_t* b = take(8);
          std::uint64_t u = 0;
          for (int k = 0; k < 8; ++k) u = (u << 8) | b[k];
          Ptr v = make(Kind::Float);
          std::memcpy(&v->f, &u, 8);
          push(v);
          break;
        }
        case 'X':
          pushString(Kind::Str, le32(take(4)));
          break;
        case 0x8c:
          pushString(Kind::Str, take(1)[0]);
          break;
        case 'C':
          pushString(Kind::Bytes, take(1)[0]);
          break;
        case 'B':
          pushString(Kind::Bytes, le32(take(4)));
          break;
        case 'c': {  // GLOBAL: "module\nname\n"
          const std::string module = line();
          const std::string name = line();
          push(global(module, name));
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          Ptr name = pop();
          Ptr module = pop();
          if (module->kind != Kind::Str || name->kind != Kind::Str)
            error("STACK_GLOBAL of a " + std::string(kindName(module->kind)) + " and a " +
                  kindName(name->kind));
          push(global(module->s, name->s));
          break;
        }
        case 'R': {
          Ptr args = pop();
          Ptr callable = pop();
          push(reduce(*callable, *args));
          break;
        }
        case 'b': {  // BUILD: the state of an OrderedDict (_metadata) or of a numpy.dtype
          Ptr state = pop();
          const Kind k = top()->kind;
          if (k != Kind::Dict && k != Kind::Dtype)
            error(std::string("BUILD on a ") + kindName(k) +
                  ", expected an OrderedDict or a dtype");
          break;
        }
        case 'Q': {  // BINPERSID
          Ptr pid = pop();
          if (persistent_ == nullptr) error("a persistent id, which this file may not hold");
          push(persistent_(*pid, ctx_, what_));
          break;
        }
        default: {
          char hex[8];
          std::snprintf(hex, sizeof hex, "0x%02x", op);
          error(std::string("pickle opcode ") + hex + " is not one a " +
                (allowed_ == Allowed::Checkpoint ? "state_dict" : "parameter file") +
                " uses; refused");
        }
      }
    }
  }

 private:
  [[noreturn]] void error(const std::string& m) const {
    fail(what_, "pickle at byte " + std::to_string(pos()) + ": " + m);
  }
  std::size_t pos() const { return static_cast<std::size_t>(p_ - start_()); }
  const std::uint8_t* start_() const { return end_ - total_; }

  const std::uint8_t* take(std::size_t n) {
    if (static_cast<std::size_t>(end_ - p_) < n) error("truncated");
    const std::uint8_t* r = p_;
    p_ += n;
    return r;
  }
  std::string line() {
    const std::uint8_t* nl = static_cast<const std::uint8_t*>(
        std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_)));
    if (nl == nullptr || nl - p_ > 256) error("GLOBAL without its newline");
    std::string s(reinterpret_cast<const char*>(p_), static_cast<std::size_t>(nl - p_));
    p_ = nl + 1;
    return s;
  }
  void push(Ptr v) {
    if (stack_.size() >= kMaxStack) error("stack deeper than " + std::to_string(kMaxStack));
    stack_.push_back(std::move(v));
  }
  void pushInt(std::int64_t i) {
    Ptr v = make(Kind::Int);
    v->i = i;
    push(v);
  }
  void pushString(Kind k, std::size_t n) {
    Ptr v = make(k);
    const std::uint8_t* b = take(n);
    v->s.assign(reinterpret_cast<const char*>(b), n);
    push(v);
  }
  std::size_t stackAboveMark() const {
    return stack_.size() - (marks_.empty() ? 0 : marks_.back());
  }
  Ptr pop() {
    if (stackAboveMark() == 0) error("pop from an empty stack");
    Ptr v = stack_.back();
    stack_.pop_back();
    return v;
  }
  Ptr& top() {
    if (stackAboveMark() == 0) error("empty stack");
    return stack_.back();
  }
  std::vector<Ptr> popMark() {
    if (marks_.empty()) error("no MARK");
    const std::size_t m = marks_.back();
    marks_.pop_back();
    std::vector<Ptr> items(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m);
    return items;
  }
  void grow(Value& parent, const Ptr& child) {
    parent.depth = std::max(parent.depth, child->depth + 1);
    if (parent.depth > kMaxDepth) error("values nest deeper than " + std::to_string(kMaxDepth));
  }
  Ptr tupleOf(std::vector<Ptr> items) {
    Ptr t = make(Kind::Tuple);
    for (const Ptr& c : items) grow(*t, c);
    t->items = std::move(items);
    return t;
  }
  void appendTo(Ptr& list, std::vector<Ptr> items) {
    if (list->kind != Kind::List) error(std::string("APPEND to a ") + kindName(list->kind));
    for (const Ptr& c : items) {
      if (c.get() == list.get()) error("a list that contains itself");
      grow(*list, c);
      list->items.push_back(c);
    }
  }
  void setItems(Ptr& dict, std::vector<Ptr> kv) {
    if (dict->kind != Kind::Dict) error(std::string("SETITEM on a ") + kindName(dict->kind));
    if (kv.size() % 2 != 0) error("SETITEMS with an odd number of values");
    for (std::size_t k = 0; k < kv.size(); k += 2) {
      if (kv[k + 1].get() == dict.get()) error("a dict that contains itself");
      grow(*dict, kv[k]);
      grow(*dict, kv[k + 1]);
      dict->dict.emplace_back(kv[k], kv[k + 1]);
    }
  }
  void memoPut(std::size_t index) {
    if (stackAboveMark() == 0) error("memo put from an empty stack");
    if (index >= kMaxMemo) error("memo index " + std::to_string(index) + " is too large");
    if (memo_.size() <= index) memo_.resize(index + 1);
    memo_[index] = stack_.back();
  }
  Ptr memoGet(std::size_t index) {
    if (index >= memo_.size() || !memo_[index])
      error("memo index " + std::to_string(index) + " was never stored");
    return memo_[index];
  }
  Ptr global(const std::string& module, const std::string& name) {
    const std::string full = module + "." + name;
    static const char* const kCheckpoint[] = {"collections.OrderedDict",
                                              "torch._utils._rebuild_tensor_v2",
                                              "torch.FloatStorage", "torch.LongStorage"};
    static const char* const kParams[] = {"numpy.core.multiarray.scalar", "numpy.dtype",
                                          "torch.nn.functional.relu"};
    bool ok = false;
    if (allowed_ == Allowed::Checkpoint) {
      for (const char* g : kCheckpoint) ok = ok || full == g;
    } else {
      for (const char* g : kParams) ok = ok || full == g;
    }
    if (!ok) {
      error("global '" + full + "' is not one of those a " +
            (allowed_ == Allowed::Checkpoint
                 ? std::string("state_dict may name (collections.OrderedDict, "
                               "torch._utils._rebuild_tensor_v2, torch.FloatStorage, "
                               "torch.LongStorage)")
                 : std::string("parameter file may name (numpy.core.multiarray.scalar, "
                               "numpy.dtype, torch.nn.functional.relu)")) +
            "; refused");
    }
    Ptr v = make(Kind::Global);
    v->s = full;
    return v;
  }
  Ptr reduce(const Value& callable, const Value& args) {
    if (callable.kind != Kind::Global) error(std::string("REDUCE of a ") + kindName(callable.kind));
    if (args.kind != Kind::Tuple) error("REDUCE of " + callable.s + " without an argument tuple");
    const auto& a = args.items;
    if (callable.s == "collections.OrderedDict") {
      if (!a.empty()) error("OrderedDict() with arguments");
      return make(Kind::Dict);
    }
    if (callable.s == "torch._utils._rebuild_tensor_v2") return rebuildTensor(a);
    if (callable.s == "numpy.dtype") return make(Kind::Dtype);
    if (callable.s == "numpy.core.multiarray.scalar") {
      if (a.size() != 2 || a[0]->kind != Kind::Dtype || a[1]->kind != Kind::Bytes ||
          a[1]->s.size() != 8) {
        error("numpy scalar other than an 8-byte float64");
      }
      Ptr v = make(Kind::Float);
      std::uint64_t u = 0;
      for (int k = 7; k >= 0; --k) u = (u << 8) | static_cast<std::uint8_t>(a[1]->s[k]);
      std::memcpy(&v->f, &u, 8);
      return v;
    }
    error("REDUCE of " + callable.s + ", which is not callable here");
  }
  // _rebuild_tensor_v2(storage, offset, size, stride, requires_grad, hooks): C-contiguous only.
  Ptr rebuildTensor(const std::vector<Ptr>& a) {
    if (a.size() < 4 || a[0]->kind != Kind::Storage || a[1]->kind != Kind::Int ||
        a[2]->kind != Kind::Tuple || a[3]->kind != Kind::Tuple) {
      error("_rebuild_tensor_v2 needs (storage, offset, size, stride, ...)");
    }
    const Value& st = *a[0];
    const auto& size = a[2]->items;
    const auto& stride = a[3]->items;
    if (size.size() != stride.size() || size.size() > 4)
      error("tensor of rank " + std::to_string(size.size()) + " with " +
            std::to_string(stride.size()) + " strides");
    Ptr t = make(Kind::Tensor);
    std::uint64_t numel = 1;
    for (std::size_t k = size.size(); k-- > 0;) {
      if (size[k]->kind != Kind::Int || stride[k]->kind != Kind::Int || size[k]->i < 0 ||
          size[k]->i > (1 << 24))
        error("tensor size or stride is not a small non-negative int");
      if (size[k]->i > 1 && static_cast<std::uint64_t>(stride[k]->i) != numel)
        error("tensor of storage '" + st.s + "' is not C-contiguous");
      numel *= static_cast<std::uint64_t>(size[k]->i);
      if (numel > (1u << 24)) error("tensor of more than 2^24 elements");
    }
    for (const Ptr& d : size) t->tensor.dims.push_back(static_cast<std::uint32_t>(d->i));
    const std::int64_t offset = a[1]->i;
    const std::size_t avail = st.tensor.is_int64 ? st.tensor.i64.size() : st.tensor.f32.size();
    if (offset < 0 || static_cast<std::uint64_t>(offset) > avail ||
        numel > avail - static_cast<std::size_t>(offset)) {
      error("tensor of " + std::to_string(numel) + " values at offset " + std::to_string(offset) +
            " exceeds storage '" + st.s + "' of " + std::to_string(avail));
    }
    t->tensor.is_int64 = st.tensor.is_int64;
    const auto o = static_cast<std::ptrdiff_t>(offset), n = static_cast<std::ptrdiff_t>(numel);
    if (st.tensor.is_int64) {
      t->tensor.i64.assign(st.tensor.i64.begin() + o, st.tensor.i64.begin() + o + n);
    } else {
      t->tensor.f32.assign(st.tensor.f32.begin() + o, st.tensor.f32.begin() + o + n);
    }
    return t;
  }

  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::size_t total_ = static_cast<std::size_t>(end_ - p_);
  std::string what_;
  Allowed allowed_;
  PersistentLoad persistent_;
  const void* ctx_;
  std::vector<Ptr> stack_;
  std::vector<std::size_t> marks_;
  std::vector<Ptr> memo_;
};

struct ZipContext {
  const std::vector<std::uint8_t>* bytes;
  const std::map<std::string, ZipEntry>* entries;
  std::string prefix;  // "archive/"
};

// persistent_load of ('storage', FloatStorage | LongStorage, key, location, numel).
Ptr loadStorage(const Value& pid, const void* ctx, const std::string& what) {
  const auto& z = *static_cast<const ZipContext*>(ctx);
  const auto& a = pid.items;
  if (pid.kind != Kind::Tuple || a.size() != 5 || a[0]->kind != Kind::Str || a[0]->s != "storage" ||
      a[1]->kind != Kind::Global || a[2]->kind != Kind::Str || a[4]->kind != Kind::Int) {
    fail(what, "a persistent id that is not ('storage', type, key, location, numel)");
  }
  const bool is_int64 = a[1]->s == "torch.LongStorage";
  if (!is_int64 && a[1]->s != "torch.FloatStorage")
    fail(what, "storage '" + a[2]->s + "' of type " + a[1]->s + ", expected float32 or int64");
  const std::string entry = z.prefix + "data/" + a[2]->s;
  const auto it = z.entries->find(entry);
  if (it == z.entries->end()) fail(what, "zip entry '" + entry + "' of a storage is missing");
  const std::size_t elem = is_int64 ? 8 : 4;
  const std::int64_t numel = a[4]->i;
  if (numel < 0 || static_cast<std::uint64_t>(numel) * elem != it->second.size) {
    fail(what, "storage '" + entry + "' holds " + std::to_string(it->second.size) + " bytes, not " +
                   std::to_string(numel) + " values of " + std::to_string(elem) + " bytes");
  }
  Ptr v = make(Kind::Storage);
  v->s = a[2]->s;
  v->tensor.is_int64 = is_int64;
  v->tensor.dims = {static_cast<std::uint32_t>(numel)};
  const std::uint8_t* d = z.bytes->data() + it->second.offset;
  if (is_int64) {
    v->tensor.i64.resize(static_cast<std::size_t>(numel));
    for (std::size_t k = 0; k < v->tensor.i64.size(); ++k) {
      const std::uint64_t u =
          le32(d + 8 * k) | (static_cast<std::uint64_t>(le32(d + 8 * k + 4)) << 32);
      v->tensor.i64[k] = static_cast<std::int64_t>(u);
    }
  } else {
    v->tensor.f32.resize(static_cast<std::size_t>(numel));
    for (std::size_t k = 0; k < v->tensor.f32.size(); ++k) {
      const std::uint32_t u = le32(d + 4 * k);
      std::memcpy(&v->tensor.f32[k], &u, 4);
    }
  }
  return v;
}

std::string dimsText(const std::vector<std::uint32_t>& dims) {
  std::string s = "(";
  for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? ", " : "") + std::to_string(dims[k]);
  return s + ")";
}

}  // namespace

const CheckpointTensor* Checkpoint::find(const std::string& name) const {
  for (const auto& [n, t] : entries)
    if (n == name) return &t;
  return nullptr;
}

Checkpoint parseCheckpoint(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  const auto entries = readZip(bytes, what);
  std::string pkl;
  for (const auto& e : entries) {
    const std::string& n = e.first;
    if (n.size() >= 9 && n.compare(n.size() - 9, 9, "/data.pkl") == 0 &&
        n.find('/') == n.size() - 9) {
      if (!pkl.empty()) fail(what, "two pickles ('" + pkl + "' and '" + n + "')");
      pkl = n;
    }
  }
  if (pkl.empty()) fail(what, "no '<folder>/data.pkl' entry: not a PyTorch zip checkpoint");
  ZipContext ctx{&bytes, &entries, pkl.substr(0, pkl.size() - 8)};
  const ZipEntry& e = entries.at(pkl);
  Unpickler u(bytes.data() + e.offset, e.size, what + " (" + pkl + ")", Allowed::Checkpoint,
              &loadStorage, &ctx);
  const Ptr root = u.load();
  if (root->kind != Kind::Dict) {
    fail(what, std::string("the pickle holds a ") + kindName(root->kind) +
                   ", not a state_dict (an OrderedDict of tensors)");
  }
  Checkpoint out;
  for (const auto& [k, v] : root->dict) {
    if (k->kind != Kind::Str) fail(what, "a state_dict key that is not a string");
    if (v->kind != Kind::Tensor) {
      fail(what, "entry '" + k->s + "' is a " + kindName(v->kind) + ", not a tensor");
    }
    if (out.find(k->s) != nullptr) fail(what, "entry '" + k->s + "' appears twice");
    out.entries.emplace_back(k->s, v->tensor);
  }
  return out;
}

Params parseParams(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  Unpickler u(bytes.data(), bytes.size(), what, Allowed::Params);
  const Ptr root = u.load();
  if (root->kind != Kind::Dict)
    fail(what, std::string("the pickle holds a ") + kindName(root->kind) + ", not a dict");
  const auto get = [&](const std::string& key) -> const Value& {
    for (const auto& [k, v] : root->dict)
      if (k->kind == Kind::Str && k->s == key) return *v;
    fail(what, "entry '" + key + "' is missing");
  };
  const auto integer = [&](const std::string& key) {
    const Value& v = get(key);
    if (v.kind != Kind::Int || v.i < 0 || v.i > 100000)
      fail(what, "entry '" + key + "' is a " + kindName(v.kind) + ", not a small int");
    return static_cast<int>(v.i);
  };
  Params p;
  const Value& net = get("net");
  if (net.kind != Kind::Str) fail(what, "entry 'net' is not a string");
  p.net = net.s;
  p.gnn_layers = integer("gnn_layers");
  p.cnn_layers = integer("cnn_layers");
  p.num_feats = integer("num_feats");
  p.grid_width = integer("grid_width");
  p.image_width = integer("image_width");
  p.num_rels = integer("num_rels");
  const Value& hidden = get("num_hidden");
  if (hidden.kind != Kind::List) fail(what, "entry 'num_hidden' is not a list");
  for (const Ptr& h : hidden.items) {
    if (h->kind != Kind::Int || h->i < 1 || h->i > kMaxModelWidth)
      fail(what, "entry 'num_hidden' holds something other than a width in [1, 4096]");
    p.num_hidden.push_back(static_cast<int>(h->i));
  }
  for (const auto& [k, v] : root->dict) {
    if (k->kind == Kind::Str && k->s == "dev_loss" && v->kind == Kind::Float) p.dev_loss = v->f;
  }
  return p;
}

Model modelFromAuthors(const Checkpoint& ck, const Params& prm) {
  const std::string what = "import-authors";
  if (prm.net != "rgcn") fail(what, "parameters: net = '" + prm.net + "', expected 'rgcn'");
  if (prm.num_feats != kNumFeatures)
    fail(what, "parameters: num_feats = " + std::to_string(prm.num_feats) +
                   ", the paper graph has " + std::to_string(kNumFeatures));
  if (prm.num_rels != kNumRelationsPaper)
    fail(what, "parameters: num_rels = " + std::to_string(prm.num_rels) + ", the paper graph has " +
                   std::to_string(kNumRelationsPaper));
  if (prm.gnn_layers < 1 || prm.gnn_layers > kMaxModelLayers ||
      static_cast<int>(prm.num_hidden.size()) != prm.gnn_layers) {
    fail(what, "parameters: gnn_layers = " + std::to_string(prm.gnn_layers) + " with " +
                   std::to_string(prm.num_hidden.size()) + " num_hidden widths");
  }
  if (prm.cnn_layers != 2)
    fail(what, "parameters: cnn_layers = " + std::to_string(prm.cnn_layers) +
                   "; only the two-convolution network (conv1, conv3) is known");
  if (prm.grid_width != 18 || prm.image_width != kMapSize)
    fail(what, "parameters: grid_width = " + std::to_string(prm.grid_width) +
                   ", image_width = " + std::to_string(prm.image_width) + "; expected 18 and 73");

  Model m;
  ModelHeader& h = m.header;
  h.kind = ModelKind::Map2D;
  h.name = "sngnn2d-authors";
  h.version = "gnns4hri/sngnn2d@b930003f3cb3810e59479ffc7d4887467f7110e8";
  h.trained = true;
  h.graph_schema = static_cast<int>(GraphSchema::Paper);
  h.num_relations = kNumRelationsPaper;
  h.gnn_widths.push_back(prm.num_feats);
  for (int w : prm.num_hidden) h.gnn_widths.push_back(w);
  h.hidden_activation = Activation::LeakyRelu;
  h.gnn_output_activation = Activation::Sigmoid;
  h.grid_n = prm.grid_width;
  h.area_m = 8.0;
  h.position_scale_m = 5.0;  // the authors' v / 500 cm
  h.count_scale = 1.0;       // the raw human count
  h.metadata["source"] = "imported from the authors' SNGNN2D.tch / SNGNN2D.prms";
  h.metadata["licence"] = "GPL-3.0 (the authors' weights; never shipped with this project)";
  {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", prm.dev_loss);
    h.metadata["authors_dev_loss"] = buf;
  }

  const auto need = [&](const std::string& name,
                        const std::vector<std::uint32_t>& dims) -> const CheckpointTensor& {
    const CheckpointTensor* t = ck.find(name);
    if (t == nullptr)
      fail(what, "checkpoint entry '" + name + "' " + dimsText(dims) + " is missing");
    if (t->is_int64) fail(what, "checkpoint entry '" + name + "' is int64, expected float32");
    if (t->dims != dims) {
      fail(what, "checkpoint entry '" + name + "' has shape " + dimsText(t->dims) + ", expected " +
                     dimsText(dims));
    }
    for (float v : t->f32)
      if (!std::isfinite(v)) fail(what, "checkpoint entry '" + name + "' holds a non-finite value");
    return *t;
  };
  const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
  const int nr = kNumRelationsPaper;
  // Bases: either none (30 bases for 30 relations: weight[r] = W_r) or w_comp (30, B).
  int bases = nr;
  if (const CheckpointTensor* wc = ck.find("layers.0.w_comp")) {
    if (wc->dims.size() != 2 || wc->dims[0] != u(nr) || wc->dims[1] < 1 || wc->dims[1] > 256)
      fail(what, "checkpoint entry 'layers.0.w_comp' has shape " + dimsText(wc->dims) +
                     ", expected (30, B)");
    bases = static_cast<int>(wc->dims[1]);
  }
  h.num_bases = bases;
  std::vector<std::string> used;
  for (int l = 0; l < prm.gnn_layers; ++l) {
    const std::string p = "layers." + std::to_string(l) + ".";
    const std::string q = "gnn." + std::to_string(l) + ".";
    const auto in = u(h.gnn_widths[l]), out = u(h.gnn_widths[l + 1]);
    const auto& w = need(p + "weight", {u(bases), in, out});
    m.tensors[q + "basis"] = Tensor{w.dims, w.f32};
    Tensor coeff{{u(nr), u(bases)}, std::vector<float>(static_cast<std::size_t>(nr) * bases, 0.0f)};
    if (ck.find(p + "w_comp") != nullptr || bases != nr) {
      coeff.data = need(p + "w_comp", {u(nr), u(bases)}).f32;
      used.push_back(p + "w_comp");
    } else {
      for (int r = 0; r < nr; ++r) coeff.data[static_cast<std::size_t>(r) * bases + r] = 1.0f;
    }
    m.tensors[q + "coeff"] = std::move(coeff);
    const auto& loop = need(p + "loop_weight", {in, out});
    m.tensors[q + "self"] = Tensor{loop.dims, loop.f32};
    const auto& bias = need(p + "h_bias", {out});
    m.tensors[q + "bias"] = Tensor{bias.dims, bias.f32};
    used.insert(used.end(), {p + "weight", p + "loop_weight", p + "h_bias"});
  }
  const std::uint32_t c = u(h.gnn_widths.back());
  const auto& w1 = need("conv1.weight", {c, c, 5, 5});
  const auto& b1 = need("conv1.bias", {c});
  const auto& w3 = need("conv3.weight", {c, 1, 3, 3});
  const auto& b3 = need("conv3.bias", {1});
  used.insert(used.end(), {"conv1.weight", "conv1.bias", "conv3.weight", "conv3.bias"});
  h.deconvs = {DeconvSpec{static_cast<int>(c), 5, 2, 1, Activation::Relu},
               DeconvSpec{1, 3, 2, 1, Activation::Sigmoid}};
  m.tensors["deconv.0.weight"] = Tensor{w1.dims, w1.f32};
  m.tensors["deconv.0.bias"] = Tensor{b1.dims, b1.f32};
  m.tensors["deconv.1.weight"] = Tensor{w3.dims, w3.f32};
  m.tensors["deconv.1.bias"] = Tensor{b3.dims, b3.f32};
  // Everything else must be the unused batch norm (its forward line is disabled).
  for (const auto& entry : ck.entries) {
    const std::string& name = entry.first;
    if (std::find(used.begin(), used.end(), name) != used.end()) continue;
    if (name.rfind("bnorm1.", 0) == 0) continue;
    fail(what, "checkpoint entry '" + name + "' " + dimsText(entry.second.dims) +
                   " is not part of the known network (layers.0-" +
                   std::to_string(prm.gnn_layers - 1) + ", conv1, bnorm1, conv3)");
  }
  try {
    m.check();
  } catch (const ConfigError& e) {
    fail(what, std::string("the converted model does not check: ") + e.what());
  }
  return m;
}

Model importAuthors(const std::filesystem::path& checkpoint, const std::filesystem::path& params) {
  constexpr std::size_t kMaxBytes = 256u << 20;
  std::vector<std::uint8_t> ck, prm;
  try {
    ck = readFileBytes(checkpoint, kMaxBytes);
    prm = readFileBytes(params, kMaxBytes);
  } catch (const FileError& e) {
    throw ModelFileError(std::string("import-authors: ") + e.what());
  }
  return modelFromAuthors(parseCheckpoint(ck, "checkpoint '" + checkpoint.string() + "'"),
                          parseParams(prm, "parameters '" + params.string() + "'"));
}

}  // namespace sngnn2d::authors
