// Feasibility studies of the landing generator (paper section IV-B): a constant-wind sweep
// (headwinds stretch the horizon, docs/method.md, "Choices where the paper is silent") and a grid
// of start positions, cases solved in parallel.
#ifndef PERCHLAND_STUDIES_H_
#define PERCHLAND_STUDIES_H_

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "perchland/generation/generation.h"
#include "perchland/model/aircraft_params.h"
#include "perchland/problem/scenario.h"

namespace perchland {

struct StudyCase {
  std::string label;  // e.g. "wind_-2.0" or "start_-290_-210"
  Scenario scenario;
};

// A study's moves beyond one GenerateLanding from the case's guess.
enum class StudyMove {
  kFromTheGuess,    // GenerateLanding on the case alone
  kChainBack,       // RunWindStudy's chain back from a stronger headwind
  kNeighbourStart,  // RunStartStudy's rounds: from a neighbouring start's landing
};

struct StudyCaseResult {
  StudyCase study_case;
  GenerationStatus status = GenerationStatus::kInvalidInput;
  std::string reason;
  double objective = 0.0;
  double solve_seconds = 0.0;
  int iterations = 0;
  double max_defect = 0.0, max_violation = 0.0;  // by independent re-integration
  double deep_stall_alpha = 0.0;                 // rad (0 when no stable window)
  double z_tf = 0.0, airspeed_tf = 0.0;
  // How the landing was found: the study's own move (from the guess, the wind study's chain
  // back, the start study's neighbour rounds), and the generator's stage in that solve
  // (GenerationResult::found_by).
  StudyMove move = StudyMove::kFromTheGuess;
  GenerationStage stage = GenerationStage::kColdStart;
  Trajectory trajectory;
  bool Feasible() const {
    return status == GenerationStatus::kConverged || status == GenerationStatus::kFeasible;
  }
};

// "chain_back" and "neighbour_start" for those moves, else the stage's GenerationStageName
// (the study.csv column found_by).
const char* FoundByName(const StudyCaseResult& result);
// The inverse of FoundByName; false for a name that is neither.
bool ParseFoundBy(const std::string& name, StudyMove* move, GenerationStage* stage);

// Hooks of a study run: streaming each solve to disk as it finishes, resuming from what an
// interrupted run stored, stopping early. A solve is named by a key: the case label for
// RunStudy; "<label>/out" (from the guess) and "<label>/back" (the chain back) for a headwind
// of RunWindStudy; "<label>/round<r>" for RunStartStudy's neighbour rounds.
struct StudyHooks {
  // Each solve's result as it finishes (calls are serialised).
  std::function<void(const std::string& key, const StudyCaseResult& result)> on_solved;
  // An earlier run's result of the solve `key`, or nullopt to solve it now. Results recalled
  // exactly (every double, the trajectory) give the study an uninterrupted run gives.
  std::function<std::optional<StudyCaseResult>(const std::string& key)> recall;
  // Set (e.g. by a SIGINT handler) to start no more solves; the cases not solved then come
  // back with status kInvalidInput and the reason "not run: interrupted".
  const std::atomic<bool>* stop = nullptr;
};

// u_s from `from` to `to` (inclusive) in steps of `step` (sign taken from to - from).
std::vector<StudyCase> WindStudyCases(const Scenario& base, double from, double to, double step);
// Starts on [x_lo, x_hi] x [z_lo, z_hi] with `spacing`.
std::vector<StudyCase> StartGridCases(const Scenario& base, double x_lo, double x_hi, double z_lo,
                                      double z_hi, double spacing);

struct StudyOptions {
  GenerationOptions generation;  // every solve's (its threads set to 1 when cases run side by side)
  int threads = 0;               // cases solved side by side (0: all cores)
  // Called after each solve (serialised); total grows when a study adds solves.
  std::function<void(int done, int total)> progress;
  StudyHooks hooks;
  int neighbour_rounds = 6;  // RunStartStudy: at most this many rounds (0: none)
  bool chain_back = true;    // RunWindStudy: the chain back (not with a free t_f)
};

// Solves every case; results in case order whatever the threads.
std::vector<StudyCaseResult> RunStudy(const AircraftParams& aircraft,
                                      const std::vector<StudyCase>& cases,
                                      const StudyOptions& options);

// The start-grid study (paper section IV-B, Fig. 6): every start from the guess (as RunStudy),
// then rounds of neighbour starts: the landing OCP has many local optima over the grid (the
// cold start's objective jumps by 10-20 % between neighbouring starts where the basin changes),
// and a neighbour's landing is a good guess for a start 2 m away. In each round every start is
// solved again from the landing of each neighbour that changed in the round before (in the
// first, of every feasible neighbour) by the direct solve (GenerationOptions::
// cold_start_paths = one path capped at kNeighbourStartIterations, no continuation, no
// feasibility restoration), and keeps the lowest landing (move kNeighbourStart); the rounds
// stop when no start changed or after options.neighbour_rounds. Two starts are neighbours when they
// share everything but (x0, z0) and lie at the smallest distance between any two starts (the
// grid spacing) of each other. A round reads only the round before, so the results do not
// depend on the threads. Keys (StudyHooks): the case label for the first solve,
// "<label>/round<r>" for a start's solves of round r; its solve_seconds and iterations count
// all of its solves. progress(done, total): total grows by each round's starts as it begins.
constexpr int kNeighbourStartIterations = 100;
std::vector<StudyCaseResult> RunStartStudy(const AircraftParams& aircraft,
                                           const std::vector<StudyCase>& cases,
                                           const StudyOptions& options);

// The wind study: every case from the guess alone (GenerateLanding, the default continuation
// plan for headwinds), side by side on options.threads. With options.chain_back (and no free t_f:
// its continuation runs over the stretched t_f), then back from the strongest feasible headwind to
// the weakest, each continued from the previous landing of that chain (the direction of
// docs/method.md, "Choices where the paper is silent"); a case keeps the lower of its landings
// (lower by more than round-off), and its solve_seconds and iterations count both.
std::vector<StudyCaseResult> RunWindStudy(const AircraftParams& aircraft,
                                          const std::vector<StudyCase>& cases,
                                          const StudyOptions& options);

// True when the result is a placeholder for a solve a stopped study did not run.
bool NotRun(const StudyCaseResult& result);

}  // namespace perchland

#endif  // PERCHLAND_STUDIES_H_
