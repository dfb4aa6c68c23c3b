// Internal: a fixed team of threads kept by a solver (InteriorPoint keeps one from solve to
// solve), for the loops over arcs and nodes that run several times per iteration: starting
// threads per loop costs more than the loop (docs/results.md, "Measurements behind code
// choices").
#ifndef PERCHLAND_SRC_WORKER_TEAM_H_
#define PERCHLAND_SRC_WORKER_TEAM_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace perchland {
namespace internal {

class WorkerTeam {
 public:
  // This thread plus threads - 1 helpers (threads >= 1; 1: Run calls body on this thread).
  explicit WorkerTeam(int threads);
  ~WorkerTeam();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }
  // Chunks a Run splits [0, n) into: a few per thread, handed out as threads come free, so
  // that stages of unequal cost (nodes with more constraint rows) balance.
  int num_chunks() const { return helpers_.empty() ? 1 : kChunksPerThread * size(); }

  // Calls body(chunk, begin, end) for the num_chunks() contiguous chunks [begin, end) of
  // [0, n) (some empty when n is small), chunk c the c-th in order, on this thread and the helpers;
  // returns when all are done. body must be safe to run concurrently on disjoint chunks. Not
  // reentrant.
  using Body = std::function<void(int chunk, int begin, int end)>;
  void Run(int n, const Body& body);

  // Calls task(i) once for each i in [0, tasks) as threads come free, this one from task 0 up
  // and the helpers from the last task down (tasks < 65536), and returns when all are done: work of
  // different kinds side by side (the interior point's factorisation beside its merit evaluation).
  // task must be safe to run concurrently for different i. Not reentrant.
  void RunTasks(int tasks, const std::function<void(int task)>& task);

 private:
  static constexpr int kChunksPerThread = 4;
  // Chunk boundaries are multiples of this (but the last one, n): the solvers evaluate the
  // stages four at a time, one per lane (internal/pack4.h), and a chunk that ends inside a
  // group of four pays a whole pass for its last stages.
  static constexpr int kGrain = 4;
  void HelperLoop();
  // Runs chunks of the Run `generation` until none is left; a helper that comes late (the Run
  // finished, or the next one started) claims none. This thread claims from the first chunk
  // up, the helpers from the last one down (from_back).
  void RunChunks(std::uint64_t generation, const Body* body, int n, int chunks, bool tasks,
                 bool from_back);
  // Run and RunTasks: chunks of [0, n) (tasks: chunk i is [i, i + 1)).
  void Start(int n, int chunks, bool tasks, const Body& body);
  static void Chunk(int n, int parts, int i, int* begin, int* end);

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  // (generation << 32) | (front << 16) | back: the chunks [front, back) are unclaimed. A chunk
  // is claimed by a compare-and-swap that also checks the generation, so no claim reaches a
  // finished Run's body. Claiming from the two ends keeps each loop's stages on the thread that
  // ran them in the loop before (the same halves of [0, n) every time): the pieces a thread
  // wrote stay in its core's cache for the loops that read them.
  std::atomic<std::uint64_t> claim_{0};
  std::atomic<int> done_{0};      // chunks finished in this Run
  std::uint64_t generation_ = 0;  // guarded by mutex_ (with body_, n_, chunks_, tasks_, quit_)
  const Body* body_ = nullptr;
  int n_ = 0;
  int chunks_ = 0;
  bool tasks_ = false;
  bool quit_ = false;
};

}  // namespace internal
}  // namespace perchland

#endif  // PERCHLAND_SRC_WORKER_TEAM_H_
