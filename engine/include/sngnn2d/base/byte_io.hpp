// Little-endian binary I/O with bounds checks that name the field, and the CRC-32 the project's
// file formats end with. The one copy: model files, training checkpoints and bootstrap shards use
// it. Every multi-byte value is little-endian whatever the host; floats are IEEE-754 binary32.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sngnn2d {

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320; zlib's crc32) of `size` bytes, continuing
/// from `crc` (0 to start). crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

/// Appends little-endian values to a byte vector.
class ByteWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f32s(std::span<const float> v) {
    for (float f : v) f32(f);
  }
  void raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }
  /// A u32 length, then the bytes.
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  /// Appends the CRC-32 of everything written so far.
  void crc() { u32(crc32(bytes_.data(), bytes_.size())); }

  const std::vector<std::uint8_t>& bytes() const { return bytes_; }
  std::vector<std::uint8_t>& bytes() { return bytes_; }
  std::size_t size() const { return bytes_.size(); }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// Reads little-endian values from a byte range and refuses to read past its end. A short read
/// throws Error (any exception type constructible from a std::string) with the message
/// "<context>: truncated while reading <field> (needed N bytes at offset P, M left)".
template <typename Error = std::runtime_error>
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> data, std::string context)
      : data_(data), context_(std::move(context)) {}

  std::uint8_t u8(std::string_view field) { return *take(1, field); }
  std::uint32_t u32(std::string_view field) {
    const std::uint8_t* p = take(4, field);
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(p[k]) << (8 * k);
    return v;
  }
  std::uint64_t u64(std::string_view field) {
    const std::uint8_t* p = take(8, field);
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(p[k]) << (8 * k);
    return v;
  }
  float f32(std::string_view field) { return std::bit_cast<float>(u32(field)); }
  /// `count` floats; the length is checked before anything is allocated.
  std::vector<float> f32s(std::uint64_t count, std::string_view field) {
    if (count > remaining() / 4) fail(count > SIZE_MAX / 4 ? SIZE_MAX : count * 4, field);
    std::vector<float> v(static_cast<std::size_t>(count));
    for (float& f : v) f = f32(field);
    return v;
  }
  /// `n` raw bytes, as a pointer into the data.
  const std::uint8_t* bytes(std::size_t n, std::string_view field) { return take(n, field); }
  /// A u32 length (at most max_length, or Error naming the field and both numbers), then bytes.
  std::string str(std::uint32_t max_length, std::string_view field) {
    const std::uint32_t n = u32(field);
    if (n > max_length) {
      throw Error(context_ + ": " + std::string(field) + " length " + std::to_string(n) +
                  " exceeds the limit " + std::to_string(max_length));
    }
    const std::uint8_t* p = take(n, field);
    return std::string(reinterpret_cast<const char*>(p), n);
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }
  const std::string& context() const { return context_; }

 private:
  const std::uint8_t* take(std::size_t n, std::string_view field) {
    if (n > remaining()) fail(n, field);
    const std::uint8_t* p = data_.data() + pos_;
    pos_ += n;
    return p;
  }
  [[noreturn]] void fail(std::size_t n, std::string_view field) const {
    throw Error(context_ + ": truncated while reading " + std::string(field) + " (needed " +
                std::to_string(n) + " bytes at offset " + std::to_string(pos_) + ", " +
                std::to_string(remaining()) + " left)");
  }

  std::span<const std::uint8_t> data_;
  std::string context_;
  std::size_t pos_ = 0;
};

}  // namespace sngnn2d
