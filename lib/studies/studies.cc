#include "perchland/studies/studies.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "perchland/internal/parallel_for.h"
#include "perchland/model/dynamics.h"

namespace perchland {

std::vector<StudyCase> WindStudyCases(const Scenario& base, double from, double to, double step) {
  std::vector<StudyCase> cases;
  const double dir = to >= from ? 1.0 : -1.0;
  const int n = static_cast<int>(std::floor(std::abs(to - from) / std::abs(step) + 1e-9));
  for (int i = 0; i <= n; ++i) {
    const double us = from + dir * i * std::abs(step);
    char label[64];
    std::snprintf(label, sizeof(label), "wind_%+.2f", us);
    cases.push_back({label, WithSteadyWind(base, us)});
  }
  return cases;
}

std::vector<StudyCase> StartGridCases(const Scenario& base, double x_lo, double x_hi, double z_lo,
                                      double z_hi, double spacing) {
  std::vector<StudyCase> cases;
  const int nx = static_cast<int>(std::floor((x_hi - x_lo) / spacing + 1e-9));
  const int nz = static_cast<int>(std::floor((z_hi - z_lo) / spacing + 1e-9));
  for (int i = 0; i <= nx; ++i) {
    for (int j = 0; j <= nz; ++j) {
      Scenario s = base;
      s.x0 = x_lo + i * spacing;
      s.z0 = z_lo + j * spacing;
      char label[64];
      std::snprintf(label, sizeof(label), "start_%.1f_%.1f", s.x0, s.z0);
      cases.push_back({label, s});
    }
  }
  return cases;
}

namespace {

StudyCaseResult Solve(const AircraftParams& aircraft, const StudyCase& c,
                      const GenerationOptions& options) {
  const Scenario& s = c.scenario;
  const GenerationResult g = GenerateLanding(aircraft, s, options);
  StudyCaseResult r;
  r.study_case = c;
  r.status = g.status;
  r.reason = g.reason;
  r.objective = g.objective;
  r.solve_seconds = g.solve_seconds;
  r.iterations = g.Totals().iterations;
  r.max_defect = g.verification.max_defect;
  r.max_violation = g.verification.max_violation;
  r.deep_stall_alpha = g.phases.deep_stall_alpha;
  if (g.trajectory.states.rows() > g.trajectory.tf_index && g.trajectory.tf_index > 0) {
    const State xf = g.trajectory.StateAt(g.trajectory.tf_index);
    r.z_tf = xf[kZ];
    r.airspeed_tf = ComputeAirData(xf, s.SteadyWind()).Va;
  }
  r.trajectory = g.trajectory;
  r.stage = g.found_by;
  return r;
}

constexpr const char* kNotRun = "not run: interrupted";

StudyCaseResult NotRunResult(const StudyCase& c) {
  StudyCaseResult r;
  r.study_case = c;
  r.status = GenerationStatus::kInvalidInput;
  r.reason = kNotRun;
  return r;
}

// The result `key` of case c: recalled, or computed now by `solve` and reported; a placeholder
// when the study has been told to stop.
StudyCaseResult SolveOrRecall(const StudyCase& c, const std::string& key, const StudyHooks& hooks,
                              const std::function<StudyCaseResult()>& solve) {
  // One lock for every on_solved call, whichever thread or chain it comes from.
  static std::mutex on_solved_mutex;
  if (hooks.recall) {
    std::optional<StudyCaseResult> r = hooks.recall(key);
    if (r) {
      r->study_case = c;
      return *r;
    }
  }
  if (hooks.stop && hooks.stop->load()) return NotRunResult(c);
  StudyCaseResult r = solve();
  if (hooks.on_solved) {
    std::lock_guard<std::mutex> lock(on_solved_mutex);
    hooks.on_solved(key, r);
  }
  return r;
}

StudyCaseResult SolveOrRecall(const AircraftParams& aircraft, const StudyCase& c,
                              const GenerationOptions& options, const std::string& key,
                              const StudyHooks& hooks) {
  return SolveOrRecall(c, key, hooks, [&]() { return Solve(aircraft, c, options); });
}

// RunStartStudy's neighbours of each case: the same wind, t_f and grid step, the start at the
// smallest distance between two starts.
std::vector<std::vector<int>> StartNeighbours(const std::vector<StudyCase>& cases) {
  const int n = static_cast<int>(cases.size());
  auto comparable = [&](int i, int j) {
    const Scenario &a = cases[i].scenario, &b = cases[j].scenario;
    return a.wind_us == b.wind_us && a.tf == b.tf && a.dt == b.dt;
  };
  auto distance = [&](int i, int j) {
    return std::hypot(cases[i].scenario.x0 - cases[j].scenario.x0,
                      cases[i].scenario.z0 - cases[j].scenario.z0);
  };
  double spacing = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (comparable(i, j) && distance(i, j) > 0) spacing = std::min(spacing, distance(i, j));
  std::vector<std::vector<int>> neighbours(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (j != i && comparable(i, j) && distance(i, j) > 0 &&
          distance(i, j) <= spacing * (1 + 1e-9))
        neighbours[i].push_back(j);
  return neighbours;
}

}  // namespace

bool NotRun(const StudyCaseResult& r) {
  return r.status == GenerationStatus::kInvalidInput && r.reason == kNotRun;
}

const char* FoundByName(const StudyCaseResult& r) {
  switch (r.move) {
    case StudyMove::kChainBack:
      return "chain_back";
    case StudyMove::kNeighbourStart:
      return "neighbour_start";
    case StudyMove::kFromTheGuess:
      break;
  }
  return GenerationStageName(r.stage);
}

bool ParseFoundBy(const std::string& name, StudyMove* move, GenerationStage* stage) {
  for (StudyMove m : {StudyMove::kChainBack, StudyMove::kNeighbourStart}) {
    StudyCaseResult r;
    r.move = m;
    if (name == FoundByName(r)) {
      *move = m;
      return true;
    }
  }
  for (int i = 0; i <= static_cast<int>(GenerationStage::kFeasibilityRestoration); ++i) {
    const GenerationStage g = static_cast<GenerationStage>(i);
    if (name == GenerationStageName(g)) {
      *move = StudyMove::kFromTheGuess;
      *stage = g;
      return true;
    }
  }
  return false;
}

namespace {

// Folds a case's second solve into its result *r: a placeholder (the study was stopped)
// replaces it, the case not being complete without that solve; else the lower feasible landing
// is kept (lower by more than round-off: the same landing reached again is no change), and
// solve_seconds and iterations count both solves; when neither is feasible the second's reason
// is appended after `what` (unless null). True when the second landing was kept.
bool KeepLower(StudyCaseResult second, const char* what, StudyCaseResult* r) {
  if (NotRun(second)) {
    *r = std::move(second);
    return false;
  }
  const double seconds = r->solve_seconds + second.solve_seconds;
  const int iterations = r->iterations + second.iterations;
  const bool lower =
      second.Feasible() &&
      (!r->Feasible() || second.objective < r->objective - 1e-9 * std::abs(r->objective));
  if (lower) {
    *r = std::move(second);
  } else if (!r->Feasible() && what) {
    r->reason += std::string("; ") + what + ": " + second.reason;
  }
  r->solve_seconds = seconds;
  r->iterations = iterations;
  return lower;
}

}  // namespace

namespace {

int StudyThreads(const StudyOptions& options) {
  return options.threads > 0 ? options.threads
                             : static_cast<int>(std::thread::hardware_concurrency());
}

}  // namespace

std::vector<StudyCaseResult> RunStudy(const AircraftParams& aircraft,
                                      const std::vector<StudyCase>& cases,
                                      const StudyOptions& options) {
  const int total = static_cast<int>(cases.size());
  std::vector<StudyCaseResult> results(total);
  std::atomic<int> done{0};
  std::mutex mutex;
  const int threads = StudyThreads(options);
  const StudyHooks& hooks = options.hooks;
  const auto& progress = options.progress;
  // The cases already fill the cores: each generation runs its two paths one after the other.
  GenerationOptions per_case = options.generation;
  if (std::min(threads, total) > 1) per_case.threads = 1;
  internal::ParallelFor(total, threads, [&](int i) {
    results[i] = SolveOrRecall(aircraft, cases[i], per_case, cases[i].label, hooks);
    const int d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(d, total);
    }
  });
  return results;
}

std::vector<StudyCaseResult> RunStartStudy(const AircraftParams& aircraft,
                                           const std::vector<StudyCase>& cases,
                                           const StudyOptions& options) {
  const int n = static_cast<int>(cases.size());
  const int threads = StudyThreads(options);
  const StudyHooks& hooks = options.hooks;
  int total = n, done = 0;
  std::mutex mutex;
  auto report = [&]() {
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (options.progress) options.progress(done, total);
  };
  StudyOptions first = options;
  first.progress = [&](int, int) { report(); };
  std::vector<StudyCaseResult> results = RunStudy(aircraft, cases, first);
  GenerationOptions from_neighbour = options.generation;
  if (std::min(threads, n) > 1) from_neighbour.threads = 1;  // the starts fill the cores
  from_neighbour.warm_start_multipliers.reset();
  from_neighbour.continuation_plan.reset();
  from_neighbour.horizon_continuation = false;
  from_neighbour.restore_feasibility = false;
  from_neighbour.cold_start_paths = {
      ColdStartPath{1.0, std::nullopt, kNeighbourStartIterations, std::nullopt}};
  const std::vector<std::vector<int>> neighbours = StartNeighbours(cases);
  std::vector<char> changed(n);
  for (int i = 0; i < n; ++i) changed[i] = results[i].Feasible();
  for (int round = 1; round <= options.neighbour_rounds; ++round) {
    std::vector<int> todo;  // starts with a neighbour that changed
    for (int i = 0; i < n; ++i)
      if (!NotRun(results[i]) && std::any_of(neighbours[i].begin(), neighbours[i].end(),
                                             [&](int j) { return changed[j]; }))
        todo.push_back(i);
    if (todo.empty()) break;
    {
      std::lock_guard<std::mutex> lock(mutex);
      total += static_cast<int>(todo.size());
    }
    std::vector<StudyCaseResult> next = results;
    // char, not bool: the rounds' threads write their own entries, which must not share a word
    // (found by ThreadSanitizer: std::vector<bool> packs them into bits).
    std::vector<char> now_changed(n, 0);
    const std::string suffix = "/round" + std::to_string(round);
    internal::ParallelFor(static_cast<int>(todo.size()), threads, [&](int t) {
      const int i = todo[t];
      // The lowest landing of this round's solves from the neighbours (infeasible when none is).
      const StudyCaseResult best = SolveOrRecall(cases[i], cases[i].label + suffix, hooks, [&]() {
        StudyCaseResult lowest;
        lowest.study_case = cases[i];
        lowest.status = GenerationStatus::kInfeasible;
        lowest.reason = "no feasible landing from a neighbour's";
        double seconds = 0.0;
        int iterations = 0;
        for (int j : neighbours[i]) {
          if (!changed[j]) continue;
          GenerationOptions o = from_neighbour;
          o.initial_guess = results[j].trajectory;
          StudyCaseResult r = Solve(aircraft, cases[i], o);
          seconds += r.solve_seconds;
          iterations += r.iterations;
          if (r.Feasible() && (!lowest.Feasible() || r.objective < lowest.objective))
            lowest = std::move(r);
        }
        lowest.solve_seconds = seconds;
        lowest.iterations = iterations;
        lowest.move = StudyMove::kNeighbourStart;
        return lowest;
      });
      now_changed[i] = KeepLower(best, nullptr, &next[i]);
      report();
    });
    results = std::move(next);
    changed = now_changed;
  }
  return results;
}

std::vector<StudyCaseResult> RunWindStudy(const AircraftParams& aircraft,
                                          const std::vector<StudyCase>& cases,
                                          const StudyOptions& options) {
  const int total = static_cast<int>(cases.size());
  const int threads = StudyThreads(options);
  const StudyHooks& hooks = options.hooks;
  // The chain back continues over the headwind-stretched t_f; a free t_f has none.
  bool chain_back = options.chain_back;
  for (const StudyCase& c : cases) chain_back = chain_back && !c.scenario.tf_range;
  std::vector<int> headwinds;  // weakest first
  for (int i = 0; i < total; ++i)
    if (cases[i].scenario.wind_us < 0) headwinds.push_back(i);
  std::sort(headwinds.begin(), headwinds.end(),
            [&](int a, int b) { return cases[a].scenario.wind_us > cases[b].scenario.wind_us; });
  // Every case from the guess alone, the strongest headwinds (the longest solves) first so that
  // the last ones to finish are short.
  std::vector<int> order = headwinds;
  std::reverse(order.begin(), order.end());
  for (int i = 0; i < total; ++i)
    if (cases[i].scenario.wind_us >= 0) order.push_back(i);
  std::vector<StudyCaseResult> results(total);
  // Progress counts the chain back as cases too (at most one per headwind but the strongest).
  const int back_cases = chain_back ? std::max(0, static_cast<int>(headwinds.size()) - 1) : 0;
  int done = 0;
  std::mutex mutex;
  auto report = [&](int n) {
    std::lock_guard<std::mutex> lock(mutex);
    done += n;
    if (options.progress) options.progress(done, total + back_cases);
  };
  GenerationOptions per_case = options.generation;
  if (std::min(threads, total) > 1) per_case.threads = 1;  // the cases fill the cores
  internal::ParallelFor(total, threads, [&](int j) {
    const int i = order[j];
    const std::string key =
        cases[i].scenario.wind_us < 0 ? cases[i].label + "/out" : cases[i].label;
    results[i] = SolveOrRecall(aircraft, cases[i], per_case, key, hooks);
    report(1);
  });
  if (!chain_back) return results;
  // Back from the strongest feasible headwind, each weaker case continued from the previous
  // landing of this chain (the direction of docs/method.md, "Choices where the paper is
  // silent"). A case keeps the lower landing.
  int strongest = -1;  // position in `headwinds` of the strongest feasible one
  for (size_t h = 0; h < headwinds.size(); ++h)
    if (results[headwinds[h]].Feasible()) strongest = static_cast<int>(h);
  if (back_cases > std::max(0, strongest)) report(back_cases - std::max(0, strongest));
  if (strongest <= 0) return results;
  GenerationOptions back = options.generation;
  back.cold_start_after_continuation = false;
  Trajectory back_landing = results[headwinds[strongest]].trajectory;
  double back_wind = cases[headwinds[strongest]].scenario.wind_us;
  for (int h = strongest - 1; h >= 0; --h) {
    const int i = headwinds[h];
    back.continuation_plan = PlanFromLanding(cases[i].scenario, back_landing, back_wind);
    StudyCaseResult b = SolveOrRecall(aircraft, cases[i], back, cases[i].label + "/back", hooks);
    if (b.Feasible()) {
      back_landing = b.trajectory;
      back_wind = cases[i].scenario.wind_us;
      b.move = StudyMove::kChainBack;
    }
    KeepLower(std::move(b), "chain back", &results[i]);
    report(1);
  }
  return results;
}

}  // namespace perchland
