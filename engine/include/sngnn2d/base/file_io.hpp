// Whole-file reads and atomic writes: the one copy of write-to-temporary-then-rename.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sngnn2d {

/// A file could not be read or written. The message names the function, the path and the
/// system's reason.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `bytes` to `path` atomically: into a temporary file in the same directory (unique to
/// this process and call), flushed to disk with fsync, then renamed over `path`. A reader sees the
/// old file or the new one, never a partial one; on any failure the temporary is removed, `path`
/// is untouched and FileError says what failed.
void writeFileAtomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
/// The same for text.
void writeFileAtomic(const std::filesystem::path& path, std::string_view text);

/// The whole file, or FileError naming `path` and the reason. At most `max_bytes` are accepted
/// (FileError beyond), so a wrong path cannot make us allocate gigabytes.
std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path,
                                        std::uintmax_t max_bytes = std::uintmax_t{1} << 32);

}  // namespace sngnn2d
