// The one way core runs data-parallel loops. The caller passes the thread count and the threads
// live for the call only (core keeps no threads between calls).
//
// A loop over [0, n) is cut into chunks of `grain` indices: the cut depends on n and the grain,
// never on the thread count, and chunks run in any order on any thread. A loop that writes each
// chunk's result to its own slot and then combines the slots in chunk order therefore gives the
// same bytes for 1 thread and for 64: that is how core keeps its outputs independent of
// --threads.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace nonobtuse {

// How many threads a call may use: 0 = one per core (std::thread::hardware_concurrency).
struct Parallelism {
  unsigned threads = 1;
  unsigned resolved() const;  // threads, or the core count for 0 (at least 1)
};

// ceil(n / grain); 0 for n == 0. \pre grain > 0.
size_t chunk_count(size_t n, size_t grain);

// Calls body(chunk, begin, end) once for every chunk of [0, n), on up to `parallelism` threads
// (the calling one included). Returns when all are done; the first exception a body throws is
// rethrown here, after every started chunk has finished (later chunks are skipped).
void parallel_chunks(size_t n, size_t grain, Parallelism parallelism,
                     const std::function<void(size_t chunk, size_t begin, size_t end)>& body);

// A loop in levels: the items [level_begin[l], level_begin[l + 1]) of each level are cut into
// chunks of `grain` and run in any order on any thread, and level l + 1 starts only once level l
// is done (the threads are made once for the call). For a sequential sweep whose step for an
// item reads what earlier items wrote: put each item one level above every earlier item it
// reads, and the sweep's result does not depend on the thread count. Errors as parallel_chunks
// (no later level starts). \pre level_begin is non-decreasing; grain > 0.
void parallel_levels(const std::vector<size_t>& level_begin, size_t grain, Parallelism parallelism,
                     const std::function<void(size_t begin, size_t end)>& body);

}  // namespace nonobtuse
