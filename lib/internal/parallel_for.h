// Internal: the thread pool of the studies and the Monte Carlo.
#ifndef PERCHLAND_SRC_PARALLEL_FOR_H_
#define PERCHLAND_SRC_PARALLEL_FOR_H_

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace perchland {
namespace internal {

// Calls body(i) once for each i in [0, n), on up to `threads` threads (0: one per core),
// the indices handed out in order as threads come free; returns when all calls are done.
// When `stop` is set no further index is started. body must be safe to call concurrently.
template <typename Body>
void ParallelFor(int n, int threads, const Body& body, const std::atomic<bool>* stop = nullptr) {
  if (threads <= 0) threads = static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, n));
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int i = next++; i < n; i = next++) {
      if (stop && stop->load()) return;
      body(i);
    }
  };
  if (threads == 1) {
    worker();
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
}

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_SRC_PARALLEL_FOR_H_
