#include "perchland/tracking/faults.h"

#include "perchland/internal/option_checks.h"

namespace perchland {

bool FaultInjection::Any() const {
  return measurement_missing > 0 || measurement_nan > 0 || measurement_stale > 0 ||
         nmpc_failure > 0 || late_step > 0 || replan_failure > 0;
}

bool FaultInjection::Validate(std::string* error) const {
  auto rate = [](double r) { return r >= 0.0 && r <= 1.0; };
  return internal::OptionChecks("FaultInjection")
      .That(rate(measurement_missing), "measurement_missing", "must be in [0, 1]")
      .That(rate(measurement_nan), "measurement_nan", "must be in [0, 1]")
      .That(rate(measurement_stale), "measurement_stale", "must be in [0, 1]")
      .That(rate(nmpc_failure), "nmpc_failure", "must be in [0, 1]")
      .That(rate(late_step), "late_step", "must be in [0, 1]")
      .That(rate(replan_failure), "replan_failure", "must be in [0, 1]")
      .AtLeast("burst_steps", burst_steps, 1)
      .Done(error);
}

FaultCounts& FaultCounts::operator+=(const FaultCounts& o) {
  measurements_missing += o.measurements_missing;
  measurements_nan += o.measurements_nan;
  measurements_stale += o.measurements_stale;
  nmpc_failures += o.nmpc_failures;
  late_steps += o.late_steps;
  replan_failures += o.replan_failures;
  fallback_inputs += o.fallback_inputs;
  reference_inputs += o.reference_inputs;
  return *this;
}

// The fault stream's seed: the run's, mixed so that it is apart from the gusts' and sensors'.
FaultSchedule::FaultSchedule(const FaultInjection& faults, std::uint64_t seed)
    : faults_(faults), rng_(seed * 0x9E3779B97F4A7C15ULL + 0xFA17ULL) {}

bool FaultSchedule::Strikes(FaultKind kind) {
  const double rates[] = {faults_.measurement_missing, faults_.measurement_nan,
                          faults_.measurement_stale,   faults_.nmpc_failure,
                          faults_.late_step,           faults_.replan_failure};
  const int i = static_cast<int>(kind);
  if (!(rates[i] > 0.0)) return false;
  if (remaining_[i] > 0) {
    --remaining_[i];
    return true;
  }
  if (std::uniform_real_distribution<double>(0.0, 1.0)(rng_) >= rates[i]) return false;
  if (kind != FaultKind::kReplanFailure) remaining_[i] = faults_.burst_steps - 1;
  return true;
}

}  // namespace perchland
