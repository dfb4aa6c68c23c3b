// perch_generate: the optimal deep-stall + perch landing of a scenario.
//   perch_generate [--scenario=...] [--wind=-2] [--x0=-285 --z0=-195] [--out_dir=out/gen]
//                  [--tf=30 | --tf=free [--tf_range=15,90]]
//                  [--initial_guess=out/gen/reference.csv [--guess_wind=-1]]
// Writes reference.csv and summary.json; exit 0 only for a converged, feasible landing.
#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <utility>

#include "app_common.h"
#include "perchland/generation/generation.h"
#include "perchland/generation/replan.h"
#include "perchland/io/summary_json.h"
#include "perchland/io/trajectory_csv.h"
#include "perchland/io/yaml_loader.h"

DEFINE_string(aircraft, "", "aircraft YAML (default: data/aircraft/aerosonde.yaml)");
DEFINE_string(scenario, "", "scenario YAML (default: data/scenarios/nominal.yaml)");
DEFINE_double(wind, 0.0,
              "steady inertial wind u_s [m/s], positive = tailwind (default: the scenario's); "
              "a headwind stretches t_f by headwind_stretch * |u_s| unless --tf is given");
DEFINE_double(x0, 0.0, "start x [m] (default: the scenario's)");
DEFINE_double(z0, 0.0, "start z [m], z down (default: the scenario's)");
DEFINE_string(tf, "",
              "time at the net [s], or 'free': a decision within --tf_range (default: the "
              "scenario's timing.tf)");
DEFINE_string(tf_range, "",
              "with a free t_f: lo,hi [s] (default: the scenario's interval, else 15,90); "
              "implies --tf=free");
DEFINE_double(max_seconds, 0.0,
              "wall-clock limit [s]: then the best feasible landing found so far is returned "
              "(0: none)");
DEFINE_string(initial_guess, "",
              "a landing to start from (a reference.csv as this app writes; another grid of "
              "the same horizon is resampled): a warm start of this scenario, or with "
              "--guess_wind a continuation from that wind (default: the linear guess)");
DEFINE_double(guess_wind, 0.0,
              "with --initial_guess: the wind u_s [m/s] the guess was solved at, its t_f "
              "stretched as this scenario's; the generator continues from it to --wind (the "
              "wind study's chain, PlanFromLanding), then cold-starts if that falls short; at "
              "this scenario's own wind it is a warm start");
DEFINE_string(initial_state, "",
              "start from this state instead of trimmed level flight at (x0, z0): "
              "x,z,u,w,theta,omega_y [m, m/s, rad, rad/s], with --initial_input");
DEFINE_string(initial_input, "", "the input flown at the start: delta_e,delta_t [rad, -]");
DEFINE_int32(restoration_after, 0,
             "the direct cold start's restoration phase after this many short steps in a row "
             "(0: off; lands starts the l1 merit pins far from feasibility, at a cost where "
             "there is no landing: docs/results.md)");
DEFINE_string(out_dir, "out/generate", "output directory");

namespace {

constexpr int kExitFailed = 1;    // solved, but no converged feasible landing
constexpr int kExitBadInput = 2;  // could not run

}  // namespace

namespace perchland {
namespace {

// The scenario of --scenario with the flags applied. Throws InputError.
Scenario ScenarioOfFlags() {
  Scenario scenario = app::LoadScenarioOrDefault(FLAGS_scenario);
  app::RequireFinite("wind", FLAGS_wind);
  app::RequireFinite("x0", FLAGS_x0);
  app::RequireFinite("z0", FLAGS_z0);
  if (app::FlagSet("x0")) scenario.x0 = FLAGS_x0;
  if (app::FlagSet("z0")) scenario.z0 = FLAGS_z0;
  app::ApplyArrivalTimeFlags(FLAGS_tf, FLAGS_tf_range, &scenario);
  if (app::FlagSet("wind")) scenario = WithSteadyWind(scenario, FLAGS_wind, !app::FlagSet("tf"));
  ThrowIfProblems("scenario after flags", ValidateScenario(scenario));
  return scenario;
}

// --initial_guess (with --guess_wind: a continuation from that wind) into *options. Throws
// InputError.
void ApplyInitialGuess(const Scenario& scenario, GenerationOptions* options) {
  app::RequireFinite("guess_wind", FLAGS_guess_wind);
  if (app::FlagSet("guess_wind") && FLAGS_initial_guess.empty())
    throw InputError("--guess_wind: needs --initial_guess (the landing at that wind)");
  if (FLAGS_initial_guess.empty()) return;
  std::error_code ec;  // the output may not exist yet
  if (std::filesystem::equivalent(FLAGS_initial_guess, FLAGS_out_dir + "/reference.csv", ec))
    throw InputError("--initial_guess: " + FLAGS_initial_guess +
                     " is this run's output, which a failed run removes; copy it or choose "
                     "another --out_dir");
  Trajectory guess = ReadTrajectoryCsv(FLAGS_initial_guess);
  if (app::FlagSet("guess_wind") && FLAGS_guess_wind != scenario.wind_us) {
    if (app::FlagSet("tf") || scenario.tf_range)
      throw InputError(
          "--guess_wind: continues over the headwind-stretched t_f, not a given or free t_f");
    std::string error;
    if (!FitLandingToWind(scenario, FLAGS_guess_wind, &guess, &error))
      throw InputError("--initial_guess: " + FLAGS_initial_guess + ": " + error);
    options->continuation_plan = PlanFromLanding(scenario, guess, FLAGS_guess_wind);
  } else {
    // GenerateLanding checks that the guess spans this scenario's horizon.
    guess.tf_index = static_cast<int>(std::lround(scenario.tf / guess.dt));
    options->initial_guess = std::move(guess);
  }
}

// The generator's options of the flags. Throws InputError.
GenerationOptions OptionsOfFlags(const AircraftParams& aircraft, const Scenario& scenario) {
  GenerationOptions options;
  app::RequireFinite("max_seconds", FLAGS_max_seconds);
  if (FLAGS_max_seconds < 0) throw InputError("--max_seconds: must not be negative");
  if (FLAGS_max_seconds > 0) options.max_seconds = FLAGS_max_seconds;
  app::ApplyRestorationFlag(FLAGS_restoration_after, &options);
  ApplyInitialGuess(scenario, &options);
  if (FLAGS_initial_state.empty() != FLAGS_initial_input.empty())
    throw InputError("--initial_state and --initial_input: give both or neither");
  if (!FLAGS_initial_state.empty()) {
    const std::vector<double> x = app::ParseNumbers("initial_state", FLAGS_initial_state, 6);
    const std::vector<double> u = app::ParseNumbers("initial_input", FLAGS_initial_input, 2);
    State state;
    Input input;
    for (int i = 0; i < kStateSize; ++i) state[i] = x[i];
    for (int i = 0; i < kInputSize; ++i) input[i] = u[i];
    // The input held for the recovery's second (the bounds its response breaks are widened).
    options.start = RecoveringStart(aircraft, scenario, state, input, input.transpose(), 1.0);
  }
  return options;
}

}  // namespace
}  // namespace perchland

int main(int argc, char** argv) {
  using namespace perchland;
  app::Init(&argc, &argv, "perch_generate: optimal deep-stall + perch landing trajectory");
  Scenario scenario;
  AircraftParams aircraft;
  GenerationOptions options;
  try {
    aircraft = app::LoadAircraftOrDefault(FLAGS_aircraft);
    scenario = ScenarioOfFlags();
    options = OptionsOfFlags(aircraft, scenario);
    app::MakeDirectories(FLAGS_out_dir);
  } catch (const std::exception& e) {
    std::cerr << "perch_generate: " << e.what() << "\n";
    return kExitBadInput;
  }
  const GenerationResult result = GenerateLanding(aircraft, scenario, options);
  LOG(INFO) << "\n" << result.FullReport();
  const std::string csv = FLAGS_out_dir + "/reference.csv";
  const std::string json = FLAGS_out_dir + "/summary.json";
  try {
    if (result.status == GenerationStatus::kInvalidInput) {
      std::cerr << "perch_generate: " << result.reason << "\n";
      return kExitBadInput;
    }
    // A stale reference from an earlier run must not pass for this run's result.
    std::filesystem::remove(csv);
    if (result.Feasible())
      WriteTrajectoryCsv(csv, result.trajectory, scenario.SteadyWind(), &aircraft);
    WriteTextFileAtomically(json, GenerationSummaryJson(result, scenario));
  } catch (const std::exception& e) {
    std::cerr << "perch_generate: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (result.status != GenerationStatus::kConverged) {
    std::cerr << "perch_generate: " << GenerationStatusName(result.status) << ": " << result.reason
              << "\n";
    return kExitFailed;
  }
  std::cout << result.BriefReport() << "\nwrote " << csv << " and " << json << "\n";
  return 0;
}
