#include "parallel/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <barrier>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace nonobtuse {

unsigned Parallelism::resolved() const {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

size_t chunk_count(size_t n, size_t grain) {
  return n == 0 ? 0 : (n - 1) / grain + 1;
}

void parallel_chunks(size_t n, size_t grain, Parallelism parallelism,
                     const std::function<void(size_t, size_t, size_t)>& body) {
  const size_t chunks = chunk_count(n, grain);
  const size_t threads = std::min<size_t>(parallelism.resolved(), chunks);
  if (threads <= 1) {
    for (size_t c = 0; c < chunks; ++c) body(c, c * grain, std::min(n, (c + 1) * grain));
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto work = [&] {
    for (;;) {
      const size_t c = next.fetch_add(1, std::memory_order_relaxed);
      if (c >= chunks || failed.load(std::memory_order_relaxed)) return;
      try {
        body(c, c * grain, std::min(n, (c + 1) * grain));
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
      }
    }
  };
  {
    std::vector<std::jthread> helpers;
    helpers.reserve(threads - 1);
    for (size_t t = 1; t < threads; ++t) helpers.emplace_back(work);
    work();
  }  // the jthreads join here
  if (first_error) std::rethrow_exception(first_error);
}

void parallel_levels(const std::vector<size_t>& level_begin, size_t grain, Parallelism parallelism,
                     const std::function<void(size_t, size_t)>& body) {
  const size_t levels = level_begin.empty() ? 0 : level_begin.size() - 1;
  if (levels == 0) return;
  const size_t n = level_begin.back() - level_begin.front();
  const size_t threads = std::min<size_t>(parallelism.resolved(), chunk_count(n, grain));
  if (threads <= 1) {
    for (size_t l = 0; l < levels; ++l)
      for (size_t b = level_begin[l]; b < level_begin[l + 1]; b += grain)
        body(b, std::min(level_begin[l + 1], b + grain));
    return;
  }
  // One counter per level, so that no thread has to reset one another may still be reading.
  std::vector<std::atomic<size_t>> next(levels);
  for (size_t l = 0; l < levels; ++l) next[l] = level_begin[l];
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  std::barrier<> level_done(static_cast<std::ptrdiff_t>(threads));
  auto work = [&] {
    for (size_t l = 0; l < levels; ++l) {
      const size_t end = level_begin[l + 1];
      for (;;) {
        const size_t b = next[l].fetch_add(grain, std::memory_order_relaxed);
        if (b >= end || failed.load(std::memory_order_relaxed)) break;
        try {
          body(b, std::min(end, b + grain));
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!first_error) first_error = std::current_exception();
          failed = true;
        }
      }
      level_done.arrive_and_wait();
    }
  };
  {
    std::vector<std::jthread> helpers;
    helpers.reserve(threads - 1);
    for (size_t t = 1; t < threads; ++t) helpers.emplace_back(work);
    work();
  }
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace nonobtuse
