#include "sngnn2d/base/file_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

namespace sngnn2d {
namespace {

std::string reason(int err) {
  return std::generic_category().message(err);
}

// Writes all of [data, data + n) to fd, retrying short writes and EINTR.
bool writeAll(int fd, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

void writeFileAtomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  const auto fail = [&](const std::string& what, int err) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw FileError("writeFileAtomic: " + what + " '" + tmp.string() + "' for '" + path.string() +
                    "': " + reason(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw FileError("writeFileAtomic: cannot create '" + tmp.string() + "' for '" + path.string() +
                    "': " + reason(err));
  }
  if (!writeAll(fd, bytes.data(), bytes.size())) {
    const int err = errno;
    ::close(fd);
    fail("cannot write", err);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail("cannot flush", err);
  }
  if (::close(fd) != 0) fail("cannot close", errno);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail("cannot rename", ec.value());
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view text) {
  writeFileAtomic(path, std::span<const std::uint8_t>(
                            reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path,
                                        std::uintmax_t max_bytes) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError("readFileBytes: cannot open '" + path.string() + "': " + ec.message());
  if (size > max_bytes) {
    throw FileError("readFileBytes: '" + path.string() + "' is " + std::to_string(size) +
                    " bytes, more than the limit of " + std::to_string(max_bytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError("readFileBytes: cannot open '" + path.string() + "'");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    throw FileError("readFileBytes: short read of '" + path.string() + "' (" +
                    std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes)");
  }
  return bytes;
}

}  // namespace sngnn2d
