"""perchland: deep-stall perch landing of a fixed-wing UAV, from Python.

Generate the optimal landing (an interior point on the multiple-shooting OCP) and track it
with the NMPC under Dryden gusts, as the C++ library and its apps do::

    import perchland
    aircraft = perchland.load_aircraft()          # the bundled Aerosonde
    scenario = perchland.load_scenario()          # the bundled nominal landing
    landing = perchland.generate(aircraft, scenario)
    print(landing.objective, landing.states.shape)  # 908.61, (246, 6)
    run = perchland.track(aircraft, scenario, landing, seed=1)
    summary, runs = perchland.monte_carlo(aircraft, scenario, landing, runs=100)

Units are SI, z points down, angles are radians. Bad input raises ValueError with the
library's message. The solves release the GIL, so threads can run several at once.
The list and optional fields of the option and plan objects (GenerationOptions.cold_start_paths
and .continuation_plan, ContinuationPlan.paths, ContinuationPath.legs, ...) read as copies:
change one and assign it back (`legs = path.legs; legs.append(leg); path.legs = legs`).
"""
import json as _json
import os as _os

from ._perchland import (  # noqa: F401  (the public names)
    Actuator,
    Aircraft,
    ColdStartPath,
    ContinuationLeg,
    ContinuationPath,
    ContinuationPlan,
    ContinuationPoint,
    ContinuationQuantity,
    ContinuationStartKind,
    ContinuationStepRule,
    GenerationOptions,
    GenerationResult,
    Gusts,
    InteriorPointOptions,
    InputError,
    Interval,
    ModelMismatch,
    Plant,
    Scenario,
    SensorNoise,
    Sensors,
    TrackResult,
    Trajectory,
    WindChange,
    default_data_dir,
    default_headwind_plan,
    default_sensor_noise,
    load_aircraft,
    load_scenario,
    read_reference,
)
from . import _perchland

__all__ = [
    "Actuator", "ModelMismatch", "Plant", "SensorNoise", "Sensors", "WindChange",
    "default_sensor_noise",
    "Aircraft", "ColdStartPath", "ContinuationLeg", "ContinuationPath", "ContinuationPlan",
    "ContinuationPoint", "ContinuationQuantity", "ContinuationStartKind", "ContinuationStepRule",
    "GenerationOptions", "GenerationResult", "Gusts", "InputError",
    "InteriorPointOptions", "Interval",
    "Scenario", "TrackResult", "Trajectory", "default_data_dir", "default_headwind_plan",
    "generate", "load_aircraft",
    "load_scenario", "merge_shards", "monte_carlo", "plan_from_landing", "read_reference", "replan",
    "track",
]

_OPTION_NAMES = (
    "cold_start_paths", "threads", "horizon_continuation", "continuation_plan",
    "cold_start_after_continuation", "restore_feasibility",
    "feasibility_tolerance", "max_seconds", "log_progress", "max_iterations", "tolerance",
    "solver",
)


def _generation_options(caller, options, base=None):
    """GenerationOptions (quiet; `base` or the defaults) with the named fields set; ValueError
    naming an unknown one."""
    o = GenerationOptions() if base is None else base
    o.log_progress = False
    for name, value in options.items():
        if name not in _OPTION_NAMES:
            raise ValueError(f"{caller}: unknown option '{name}' (known: "
                             f"{', '.join(_OPTION_NAMES)})")
        setattr(o, name, value)
    return o


def _trajectory(value, scenario, what):
    """A Trajectory from a result, a Trajectory, a reference.csv path, or a (states, inputs)
    pair on scenario.dt."""
    if isinstance(value, (str, _os.PathLike)):
        return read_reference(_os.fspath(value), scenario)
    if isinstance(value, GenerationResult):
        return value.trajectory
    if isinstance(value, Trajectory):
        return value
    try:
        states, inputs = value
    except (TypeError, ValueError):
        raise ValueError(
            f"{what} must be a GenerationResult, a Trajectory or a (states, inputs) pair")
    tf_index = int(round(scenario.tf / scenario.dt))
    return Trajectory(states, inputs, scenario.dt, tf_index)


def generate(aircraft, scenario, initial_guess=None, **options):
    """Solves the landing OCP of `scenario` and returns a GenerationResult.

    initial_guess: a previous GenerationResult, a Trajectory, or a (states, inputs) pair of
    arrays of shapes (N+1, 6) and (N, 2) on the scenario's grid (other grids of the same
    horizon are resampled). Without it the linear guess of docs/method.md is used.
    options: fields of GenerationOptions, e.g. max_seconds=60, threads=1, log_progress=True,
    cold_start_paths=[ColdStartPath()] (the direct solve alone), max_iterations, tolerance,
    solver=InteriorPointOptions(...) (every field of the interior point; max_iterations and
    tolerance set the same two fields of it), continuation_plan=ContinuationPlan (run before
    the cold start; cold_start_after_continuation=False returns its outcome alone, e.g.
    plan_from_landing(...)), restore_feasibility=False (no infeasibility minimisation when
    nothing is feasible).
    The result is never an exception for an infeasible scenario: check `feasible`,
    `status` and `reason`. Invalid input (a bad scenario, an unknown or bad option) raises
    ValueError.
    """
    o = _generation_options("generate", options)
    if initial_guess is not None:
        o.set_initial_guess(_trajectory(initial_guess, scenario, "initial_guess"))
    return _perchland._generate(aircraft, scenario, o)


def replan(aircraft, scenario, previous, now, state, input, wind_us=None, wind_ws=None,
           recovery_time=1.0, **options):
    """The rest of the landing `previous` (a GenerationResult) from a state in flight.

    now: the time [s] of `previous` the aircraft is at (on its grid, before its t_f);
    state: (x, z, u, w, theta, omega_y) there; input: (delta_e, delta_t) being flown;
    wind_us, wind_ws: the steady wind now believed (default: the scenario's);
    recovery_time: the seconds over which bounds the previous inputs' response breaks are
    widened (generation/replan.h). options: as generate's. The result's trajectory starts at
    `now` (its node k at now + k dt). Invalid input raises ValueError.
    """
    o = _generation_options("replan", options, _perchland._replan_generation_options())
    us = scenario.wind_us if wind_us is None else wind_us
    ws = scenario.wind_ws if wind_ws is None else wind_ws
    return _perchland._replan(aircraft, scenario, previous, float(now), list(state), list(input),
                              float(us), float(ws), float(recovery_time), o)


def plan_from_landing(scenario, landing, from_wind_us):
    """A ContinuationPlan from `landing` (a GenerationResult, Trajectory, reference.csv path or
    (states, inputs) pair on scenario.dt: a landing of this scenario at the wind
    `from_wind_us`, its t_f stretched as the scenario's is) to the scenario's wind:
    into a stronger headwind by L steps with the end excursion, into a weaker one over the wind
    with t_f stretched along. Both winds are headwinds or calm, and they differ (at the
    scenario's own wind pass the landing as initial_guess). Pass the plan to
    generate(..., continuation_plan=plan)."""
    if isinstance(landing, (str, _os.PathLike)):
        trajectory = _perchland._read_trajectory_csv(_os.fspath(landing))
    elif isinstance(landing, (GenerationResult, Trajectory)):
        trajectory = _trajectory(landing, scenario, "landing")
    else:
        try:
            states, inputs = landing
        except (TypeError, ValueError):
            raise ValueError("landing must be a GenerationResult, a Trajectory, a reference.csv "
                             "path or a (states, inputs) pair")
        trajectory = Trajectory(states, inputs, scenario.dt, len(inputs))
    # Its t_f is set at from_wind_us's; ValueError when the landing does not fit there.
    return _perchland._plan_from_landing(scenario, trajectory, float(from_wind_us))


_REPLAN_SETTINGS = ("wind_threshold", "vertical_wind_threshold", "max_wind_step",
                    "wind_persistence", "max_seconds")
_ABORT_SETTINGS = ("arrival_airspeed_margin", "arrival_height_margin", "decision_before_tf",
                   "late_decision_before_tf", "late_decision_margin", "early_prediction_aborts")
_ESTIMATOR_SETTINGS = ("wind_change_window", "wind_change_threshold", "model_monitor_gate",
                       "model_monitor_earliest_time", "model_monitor_persistence")


def _controller(reference, estimate, replan, abort, replan_tf_range, faults=None,
                replan_settings=None, abort_settings=None, estimator_settings=None):
    c = _perchland._Controller()
    for name, settings, keys in (("replan", replan_settings, _REPLAN_SETTINGS),
                                 ("abort", abort_settings, _ABORT_SETTINGS),
                                 ("estimator", estimator_settings, _ESTIMATOR_SETTINGS)):
        for key, value in dict(settings or {}).items():
            if key not in keys:
                raise ValueError(f"{name}_settings: unknown key {key!r} (one of {', '.join(keys)})")
            setattr(c, f"{name}_{key}", float(value))
    if faults is not None:
        f = _perchland.Faults()
        for key, value in dict(faults).items():
            if not hasattr(f, key):
                raise ValueError(f"faults: unknown key {key!r}")
            setattr(f, key, value)
        c.faults = f
    if estimate not in (False, True, "offset_free"):
        raise ValueError("estimate: expected False, True or 'offset_free'")
    c.estimate = bool(estimate)
    c.offset_free = estimate == "offset_free"
    c.replan = bool(replan)
    c.abort = bool(abort)
    if isinstance(reference, GenerationResult):
        c.use_multipliers_of(reference)
    if replan_tf_range is not None:
        lo, hi = replan_tf_range
        if not lo <= hi:
            raise ValueError("replan_tf_range: expected (lo, hi) with lo <= hi")
        c.replan_tf_range = (float(lo), float(hi))
    return c


def track(aircraft, scenario, reference, seed=1, gusts=True, estimate=False, replan=False,
          abort=False, replan_tf_range=None, faults=None, replan_settings=None,
          abort_settings=None, estimator_settings=None):
    """Flies `reference` (a GenerationResult or Trajectory) with the NMPC in the plant.

    One closed loop from t0 to t_f with the Dryden gusts of `seed` (the run perch_track
    --seed=SEED --runs=1 flies) in scenario.plant (the model by default). estimate: the
    controller sees the sensors only (an EKF of state and wind; "offset_free": the filter that
    estimates the lift, drag and moment scale factors too); replan: re-planning in flight
    (free arrival within replan_tf_range=(lo, hi) s when given); abort: the go-around, with
    the arrival predicted at the decision point (TrackResult.predicted_arrival); faults: a
    dict of perchland.Faults fields (rates per step, burst_steps) injected into the loop;
    replan_settings: a dict of wind_threshold, vertical_wind_threshold, max_wind_step,
    wind_persistence (InFlightReplanOptions) and max_seconds (a re-plan's limit), as the
    --replan_* flags of perch_track; abort_settings: arrival_airspeed_margin [m/s]
    (--abort_airspeed_margin), arrival_height_margin [m] (--abort_height_margin),
    decision_before_tf [s] (--abort_decision_time),
    late_decision_before_tf [s] (--abort_late_decision_time), late_decision_margin [m] and
    early_prediction_aborts (--abort_on_either_prediction);
    estimator_settings: wind_change_window [s] (0: off) and
    wind_change_threshold [m/s] of the filter's wind-change detection
    (--wind_change_detection), model_monitor_gate (0: off), model_monitor_earliest_time [s] and
    model_monitor_persistence [s] of its model monitor (--model_monitor). Unknown keys and bad
    values raise ValueError.
    Returns a TrackResult: t, states (K, 6), inputs (K, 2), applied_inputs, estimates,
    wind (K, 4), wind_changes (K,), reference_states, gusts (K, 2), airspeed, alpha,
    solve_seconds, tracked, met,
    requirements (the success test at t_f), outcome ("landed", "aborted", "missed"),
    scale_estimates (K, 3), model_mismatch_t (when the model monitor judged the model off; -1:
    never), replans, abort, predicted_arrival and faults (the counts).
    """
    if seed < 0:
        raise ValueError("seed must not be negative")
    return _perchland._track(aircraft, scenario, _trajectory(reference, scenario, "reference"),
                             int(seed), bool(gusts),
                             _controller(reference, estimate, replan, abort, replan_tf_range,
                                         faults, replan_settings, abort_settings,
                                         estimator_settings))


def monte_carlo(aircraft, scenario, reference, runs=100, seed=1, threads=0, gusts=True,
                shard=None, out_dir=None, estimate=False, replan=False, abort=False,
                replan_tf_range=None, faults=None, replan_settings=None, abort_settings=None,
                estimator_settings=None):
    """The gusty Monte Carlo: runs seeded seed, seed + 1, ... on `threads` (0: all cores).

    reference: a GenerationResult, a Trajectory, or the path of a reference.csv.
    Returns (summary, per_run): summary is the dict perch_track writes as summary.json
    (runs, tracked, met_requirements, final x/z/Va statistics, NMPC step times, settings);
    per_run holds numpy arrays by run index, named as the fields of summary.json's per_run:
    seed, tracked, met_requirements, x, z, Va (at t_f) and max_position_error, and outcome (a
    list of "landed", "aborted", "missed"). The controller keywords are track()'s.

    With out_dir the study is written there as perch_track writes it (run_NNN.csv,
    run_NNN.json, summary.json) and (summary, None) is returned. shard=(i, n) runs only shard
    i of n (contiguous blocks of run indices, seeds as in the whole study), as perch_track
    --shard=i/n does; merge_shards joins the shard directories.
    """
    if seed < 0:
        raise ValueError("seed must not be negative")
    shard_index, shard_count = (0, 1) if shard is None else shard
    source = _os.fspath(reference) if isinstance(reference, (str, _os.PathLike)) else "python"
    trajectory = _trajectory(reference, scenario, "reference")
    if out_dir is not None:
        path = _perchland._monte_carlo_study(
            aircraft, scenario, trajectory, int(runs), int(seed), int(threads), bool(gusts),
            int(shard_index), int(shard_count), _os.fspath(out_dir), source,
            _controller(reference, estimate, replan, abort, replan_tf_range, faults,
                        replan_settings, abort_settings, estimator_settings))
        with open(path) as f:
            return _json.load(f), None
    if shard is not None:
        raise ValueError("shard needs out_dir: shards are joined from their directories")
    text, per_run = _perchland._monte_carlo(
        aircraft, scenario, trajectory, int(runs), int(seed), int(threads), bool(gusts),
        _controller(reference, estimate, replan, abort, replan_tf_range, faults,
                    replan_settings, abort_settings, estimator_settings))
    return _json.loads(text), per_run


def merge_shards(shard_dirs, out_dir):
    """Joins shard directories (monte_carlo(..., shard=(i, n), out_dir=...) or perch_track
    --shard) into out_dir as perch_merge does; returns the merged summary dict."""
    path = _perchland._merge_shards([_os.fspath(d) for d in shard_dirs], _os.fspath(out_dir))
    with open(path) as f:
        return _json.load(f)
