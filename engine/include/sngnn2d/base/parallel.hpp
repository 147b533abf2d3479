// The one thread-pool loop of the project: parallelFor with first-exception rethrow.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace sngnn2d {

/// Number of threads to use when the caller says 0 ("all"): the hardware's, at least 1.
inline int defaultThreadCount() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs f(worker, task) for every task in [0, tasks) on min(threads, tasks) threads, the calling
/// thread being worker 0 (so threads <= 1 runs everything inline, in order). Tasks are handed out
/// dynamically. When tasks throw, every thread still finishes its current task and stops taking
/// new ones; after all have joined, the exception of the lowest-numbered failed task is rethrown,
/// so the error a caller sees does not depend on scheduling.
template <typename F>
void parallelFor(int threads, std::size_t tasks, F&& f) {
  if (tasks == 0) return;
  threads = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), tasks));
  if (threads == 1) {
    for (std::size_t i = 0; i < tasks; ++i) f(0, i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::size_t error_task = tasks;
  const auto worker = [&](int w) {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1);
      if (i >= tasks) return;
      try {
        f(w, i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_task) {
          error_task = i;
          error = std::current_exception();
        }
        failed.store(true, std::memory_order_relaxed);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int w = 1; w < threads; ++w) pool.emplace_back(worker, w);
  worker(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace sngnn2d
