// The worker team behind the solvers' parallel loops (internal/worker_team.h).
#include "perchland/internal/worker_team.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <utility>
#include <vector>

namespace perchland {
namespace {

TEST(WorkerTeam, RunsEveryIndexOnceInChunksInOrder) {
  for (int threads : {1, 2, 3}) {
    internal::WorkerTeam team(threads);
    ASSERT_EQ(team.size(), threads);
    for (int n : {0, 3, 1000}) {
      // Many runs: helpers found spinning and found asleep (the second half after a pause
      // longer than their spin).
      for (int run = 0; run < 40; ++run) {
        if (run == 20) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::vector<int> count(n, 0);
        std::vector<std::pair<int, int>> range(team.num_chunks(), {-1, -1});
        team.Run(n, [&](int chunk, int begin, int end) {
          range[chunk] = {begin, end};
          for (int i = begin; i < end; ++i) ++count[i];
        });
        for (int i = 0; i < n; ++i) ASSERT_EQ(count[i], 1) << "index " << i << ", n " << n;
        ASSERT_EQ(range.front().first, 0);
        ASSERT_EQ(range.back().second, n);
        for (size_t c = 1; c < range.size(); ++c) ASSERT_EQ(range[c].first, range[c - 1].second);
      }
    }
  }
}

TEST(WorkerTeam, RunTasksRunsEachTaskOnceSideBySide) {
  for (int threads : {1, 2, 3}) {
    internal::WorkerTeam team(threads);
    for (int tasks : {0, 1, 2, 5}) {
      for (int run = 0; run < 40; ++run) {
        if (run == 20) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::vector<std::atomic<int>> count(tasks);
        for (auto& c : count) c = 0;
        team.RunTasks(tasks, [&](int i) { ++count[i]; });
        for (int i = 0; i < tasks; ++i) ASSERT_EQ(count[i].load(), 1) << "task " << i;
      }
      // Runs and task runs interleave on one team.
      std::vector<int> seen(100, 0);
      team.Run(100, [&](int, int begin, int end) {
        for (int i = begin; i < end; ++i) ++seen[i];
      });
      for (int v : seen) ASSERT_EQ(v, 1);
    }
    if (threads < 2) continue;
    // Two tasks that wait for each other finish only if they run at once.
    std::atomic<int> arrived{0};
    team.RunTasks(2, [&](int) {
      ++arrived;
      while (arrived.load() < 2) std::this_thread::yield();
    });
    EXPECT_EQ(arrived.load(), 2);
  }
}

}  // namespace
}  // namespace perchland
