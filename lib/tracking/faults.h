// Faults injected into a closed-loop run, to test that the controller never sends a
// non-finite input and recovers: measurements that do not arrive, arrive with a NaN or arrive
// stale; NMPC steps whose result is non-finite or late; re-plans whose result is lost. Each
// kind strikes at random with its own rate per step (per finished re-plan for the re-plans),
// from a random stream of the run's seed apart from the gusts' and the sensors' (a run
// without faults is the run of before, bit for bit), and lasts burst_steps steps.
#ifndef PERCHLAND_TRACKING_FAULTS_H_
#define PERCHLAND_TRACKING_FAULTS_H_

#include <array>
#include <cstdint>
#include <random>
#include <string>

namespace perchland {

struct FaultInjection {
  // A measurement that does not arrive: the controller predicts the state through its model
  // (the estimator skips its update; with the exact state, dead reckoning from the last one).
  double measurement_missing = 0.0;
  // One with a NaN in one channel: detected (a non-finite measurement is never used) and
  // treated as missing.
  double measurement_nan = 0.0;
  // The last measurement received again: detected (equal to it in every channel, as a real
  // bus's time stamps would tell) and treated as missing.
  double measurement_stale = 0.0;
  // An NMPC step whose input is non-finite: the controller falls back to its previous plan's
  // next input (then the reference's).
  double nmpc_failure = 0.0;
  // An NMPC step past its time budget: its result comes too late for the step, the command of
  // the step before is held.
  double late_step = 0.0;
  // A re-plan whose result is lost when it ends (not handed over: the abort may follow).
  double replan_failure = 0.0;
  int burst_steps = 1;  // a measurement or NMPC fault lasts this many steps

  bool Any() const;
  // True when every rate is in [0, 1] and burst_steps >= 1; else *error names each bad field.
  bool Validate(std::string* error = nullptr) const;
};

// What was injected in a run, and what the controller did about it.
struct FaultCounts {
  int measurements_missing = 0, measurements_nan = 0, measurements_stale = 0;
  int nmpc_failures = 0, late_steps = 0, replan_failures = 0;
  // Inputs the controller replaced: by its previous plan's next input; by the reference's.
  int fallback_inputs = 0, reference_inputs = 0;
  FaultCounts& operator+=(const FaultCounts& o);
};

enum class FaultKind {
  kMeasurementMissing,
  kMeasurementNan,
  kMeasurementStale,
  kNmpcFailure,
  kLateStep,
  kReplanFailure
};

// The faults of one run. Strikes(kind) is asked once per step for each kind (once per ended
// re-plan for kReplanFailure); a kind with rate 0 draws nothing.
class FaultSchedule {
 public:
  FaultSchedule(const FaultInjection& faults, std::uint64_t seed);
  bool Strikes(FaultKind kind);

 private:
  FaultInjection faults_;
  std::mt19937_64 rng_;
  std::array<int, 6> remaining_{};  // steps left of each kind's burst
};

}  // namespace perchland

#endif  // PERCHLAND_TRACKING_FAULTS_H_
