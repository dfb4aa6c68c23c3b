#include "perchland/internal/worker_team.h"

#include <glog/logging.h>

#include <chrono>

namespace perchland {
namespace internal {
namespace {
// Helpers wait this long for the next Run, yielding, before they sleep: the serial work between
// two loops of an iteration is shorter, and a wake-up from sleep costs tens of microseconds on
// a virtual machine. Yielding (not spinning) keeps a busy machine's other threads running.
constexpr auto kSpin = std::chrono::microseconds(1000);
// The first part of the wait spins on the CPU's pause hint, without a system call: a helper
// yielding in a loop slowed the serial work of the thread beside it by 5-20 % on this VM (a
// helper computing, 5 %), and most waits between two loops of an iteration are shorter than
// this (docs/results.md, "Measurements behind code choices"). Longer waits yield, so that a busy
// machine's threads still run.
constexpr auto kPause = std::chrono::microseconds(200);

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  for (int i = 0; i < 32; ++i) __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}
constexpr int kChunkBits = 32;  // claim_: the generation above these, front and back below
constexpr int kBackBits = 16;
constexpr std::uint64_t kEndMask = (std::uint64_t{1} << kBackBits) - 1;
}  // namespace

WorkerTeam::WorkerTeam(int threads) {
  for (int i = 1; i < threads; ++i) helpers_.emplace_back([this] { HelperLoop(); });
}

WorkerTeam::~WorkerTeam() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
    ++generation_;
  }
  wake_.notify_all();
  for (std::thread& t : helpers_) t.join();
}

void WorkerTeam::Chunk(int n, int parts, int i, int* begin, int* end) {
  auto boundary = [n, parts](int c) {
    if (c == parts) return n;
    const int b = static_cast<int>(static_cast<long long>(n) * c / parts);
    return b - b % kGrain;
  };
  *begin = boundary(i);
  *end = boundary(i + 1);
}

void WorkerTeam::RunChunks(std::uint64_t generation, const Body* body, int n, int chunks,
                           bool tasks, bool from_back) {
  std::uint64_t cur = claim_.load();
  for (;;) {
    const int front = static_cast<int>((cur >> kBackBits) & kEndMask);
    const int back = static_cast<int>(cur & kEndMask);
    if ((cur >> kChunkBits) != generation || front >= back) return;
    const int c = from_back ? back - 1 : front;
    const std::uint64_t next = from_back ? cur - 1 : cur + (std::uint64_t{1} << kBackBits);
    if (!claim_.compare_exchange_weak(cur, next)) continue;  // cur reloaded
    int begin = c, end = c + 1;
    if (!tasks) Chunk(n, chunks, c, &begin, &end);
    (*body)(c, begin, end);
    done_.fetch_add(1, std::memory_order_release);
    cur = claim_.load();
  }
}

void WorkerTeam::Run(int n, const Body& body) {
  if (helpers_.empty()) {
    body(0, 0, n);
    return;
  }
  Start(n, num_chunks(), false, body);
}

void WorkerTeam::RunTasks(int tasks, const std::function<void(int task)>& task) {
  if (helpers_.empty() || tasks <= 1) {
    for (int i = 0; i < tasks; ++i) task(i);
    return;
  }
  Start(tasks, tasks, true, [&task](int i, int, int) { task(i); });
}

void WorkerTeam::Start(int n, int chunks, bool tasks, const Body& body) {
  CHECK_LE(static_cast<std::uint64_t>(chunks), kEndMask) << "too many chunks for one Run";
  std::uint64_t generation;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    generation = ++generation_;
    body_ = &body;
    n_ = n;
    chunks_ = chunks;
    tasks_ = tasks;
    done_.store(0);
    claim_.store((generation << kChunkBits) | static_cast<std::uint64_t>(chunks));
  }
  wake_.notify_all();
  RunChunks(generation, &body, n, chunks, tasks, false);
  // Chunks still running on helpers (a helper not yet awake claims none: this thread did them).
  while (done_.load(std::memory_order_acquire) != chunks) std::this_thread::yield();
}

void WorkerTeam::HelperLoop() {
  std::uint64_t seen = 0;
  for (;;) {
    const auto since = std::chrono::steady_clock::now();
    while ((claim_.load(std::memory_order_acquire) >> kChunkBits) == seen) {
      const auto waited = std::chrono::steady_clock::now() - since;
      if (waited >= kSpin) break;
      if (waited < kPause) {
        CpuRelax();
      } else {
        std::this_thread::yield();
      }
    }
    const Body* body;
    int n, chunks;
    bool tasks;
    std::uint64_t generation;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_ != seen; });
      if (quit_) return;
      generation = seen = generation_;
      body = body_;
      n = n_;
      chunks = chunks_;
      tasks = tasks_;
    }
    // body is read only after a chunk is claimed
    RunChunks(generation, body, n, chunks, tasks, true);
  }
}

}  // namespace internal
}  // namespace perchland
