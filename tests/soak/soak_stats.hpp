// Figures of the soak test: percentiles, a least-squares slope, and what /proc says about a
// process. Pure functions, no DDS.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace sngnn2d::soak {

/// The q-quantile (q in [0, 1], nearest rank) of `values`; 0 when there are none.
inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  const std::size_t k = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

/// Least-squares slope dy/dx of the points (x[i], y[i]); std::nullopt for fewer than two points
/// or when every x is the same.
inline std::optional<double> leastSquaresSlope(const std::vector<double>& x,
                                               const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return std::nullopt;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  if (sxx <= 0.0) return std::nullopt;
  return sxy / sxx;
}

/// Memory and resources of a process as /proc reports them. Sizes in KiB.
struct ProcSample {
  double t_s = 0.0;              ///< seconds since the soak's publishing started
  std::uint64_t vm_rss_kib = 0;  ///< VmRSS: resident set (anonymous + file + shared memory)
  std::uint64_t rss_anon_kib = 0;
  std::uint64_t rss_file_kib = 0;
  std::uint64_t rss_shmem_kib = 0;  ///< Fast DDS shared-memory segments the process touched
  std::uint64_t vm_hwm_kib = 0;     ///< peak VmRSS since the process started
  std::uint64_t threads = 0;
  std::uint64_t open_fds = 0;
};

/// Reads /proc/<pid>/status (and counts /proc/<pid>/fd); std::nullopt when the process is gone.
inline std::optional<ProcSample> readProc(int pid) {
  const std::filesystem::path dir = std::filesystem::path("/proc") / std::to_string(pid);
  std::ifstream in(dir / "status");
  if (!in) return std::nullopt;
  ProcSample s;
  bool have_rss = false;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string key;
    std::uint64_t value = 0;
    fields >> key >> value;
    if (key == "VmRSS:") {
      s.vm_rss_kib = value;
      have_rss = true;
    } else if (key == "RssAnon:") {
      s.rss_anon_kib = value;
    } else if (key == "RssFile:") {
      s.rss_file_kib = value;
    } else if (key == "RssShmem:") {
      s.rss_shmem_kib = value;
    } else if (key == "VmHWM:") {
      s.vm_hwm_kib = value;
    } else if (key == "Threads:") {
      s.threads = value;
    }
  }
  if (!have_rss) return std::nullopt;  // a zombie has no VmRSS line
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator(dir / "fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++s.open_fds;
  }
  return s;
}

}  // namespace sngnn2d::soak
