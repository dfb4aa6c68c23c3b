// An NMPC step after the first allocates nothing: the tracker, its SQP and its dense QP own
// their workspaces (docs/architecture.md, "Solvers own their workspaces"). The global
// operator new of this test binary counts every heap allocation made while a step runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "perchland/generation/generation.h"
#include "perchland/io/yaml_loader.h"
#include "perchland/model/dynamics.h"
#include "perchland/tracking/nmpc.h"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
[[maybe_unused]] void Count() {  // unused under the sanitizers (below)
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
}  // namespace

// The C allocator of this binary, counted: Eigen allocates through std::malloc, operator new
// through malloc too. (The sanitizers bring their own malloc: the test is skipped there.)
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define PERCHLAND_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  Count();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  Count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  Count();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  Count();
  return __libc_memalign(a, n);
}
void* memalign(std::size_t a, std::size_t n) {
  Count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  Count();
  *out = __libc_memalign(a, n);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace perchland {
namespace {

TEST(NmpcTracker, AStepAfterTheFirstAllocatesNothing) {
#ifndef PERCHLAND_COUNT_MALLOC
  GTEST_SKIP() << "the sanitizers replace malloc";
#endif
  const AircraftParams a = LoadAircraft(PERCHLAND_DATA_DIR "/aircraft/aerosonde.yaml");
  const Scenario s = LoadScenario(PERCHLAND_DATA_DIR "/scenarios/nominal.yaml");
  GenerationOptions go;
  go.log_progress = false;
  const GenerationResult landing = GenerateLanding(a, s, go);
  ASSERT_TRUE(landing.Feasible()) << landing.reason;
  NmpcOptions o;
  o.time_budget = std::numeric_limits<double>::infinity();  // the same steps on any machine
  NmpcTracker tracker(a, s, landing.trajectory, o);
  // The closed loop in a steady gust the NMPC is not told, so that its steps iterate (exact
  // Hessian, curvature floors, second-order corrections), over the whole approach.
  const Wind gusty = s.WindWithGust(0.15, -0.1);
  State x = landing.trajectory.StateAt(0);
  long during_steps = 0;
  int steps = 0, iterations = 0;
  for (int k = 0; k < landing.trajectory.tf_index; ++k) {
    if (k > 0) {
      allocations = 0;
      counting = true;
    }
    const NmpcStepReport r = tracker.Step(k, x);
    counting = false;
    if (k > 0) {
      during_steps += allocations.load();
      ++steps;
      iterations += r.outer_iterations;
    }
    x = Rk4Step<double>(a, x, r.input, gusty, s.dt);
  }
  // The counter sees Eigen's allocations (so a zero above is not a blind counter).
  allocations = 0;
  counting = true;
  {
    const Eigen::VectorXd v = Eigen::VectorXd::Zero(64);
    EXPECT_EQ(v.size(), 64);
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 1);
  std::cout << steps << " steps after the first, " << iterations << " SQP iterations, "
            << during_steps << " heap allocations\n";
  EXPECT_GT(steps, 200);
  EXPECT_GT(iterations, steps);  // the steps iterate: the counts cover the SQP's loop
  EXPECT_EQ(during_steps, 0) << "heap allocations in " << steps << " NMPC steps after the first";
}

}  // namespace
}  // namespace perchland
