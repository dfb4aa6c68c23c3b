"""The Python module against the C++ apps on the nominal case, plus shapes and error paths.

Run by ctest (python_module) with PYTHONPATH at the build tree's python/ and the app
binaries in PERCH_GENERATE and PERCH_TRACK.
"""
import csv
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import perchland

STATE_COLUMNS = ["x", "z", "u", "w", "theta", "omega_y"]


@pytest.fixture(scope="module")
def aircraft():
    return perchland.load_aircraft()


@pytest.fixture(scope="module")
def scenario():
    return perchland.load_scenario()


@pytest.fixture(scope="module")
def landing(aircraft, scenario):
    return perchland.generate(aircraft, scenario)


@pytest.fixture(scope="module")
def app_landing(tmp_path_factory):
    """perch_generate's reference.csv and summary.json on the bundled nominal scenario."""
    out = tmp_path_factory.mktemp("generate")
    subprocess.run([os.environ["PERCH_GENERATE"], f"--out_dir={out}", "--minloglevel=2"],
                   check=True)
    with open(out / "reference.csv") as f:
        rows = list(csv.DictReader(f))
    states = np.array([[float(r[c]) for c in STATE_COLUMNS] for r in rows])
    with open(out / "summary.json") as f:
        summary = json.load(f)
    return out / "reference.csv", states, summary


def read_run_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r[c]) for c in STATE_COLUMNS] for r in rows])


def test_generation_equals_the_app(landing, app_landing):
    _, states, summary = app_landing
    assert landing.feasible and landing.status == "converged"
    assert landing.objective == pytest.approx(summary["objective"], rel=1e-12, abs=0)
    assert np.max(np.abs(landing.states - states)) <= 1e-12
    # The dicts are summary.json's own pieces: the same keys, the same values (the stages'
    # wall-clock seconds aside).
    assert landing.phases == summary["phases"]
    assert landing.verification == {k: summary[k] for k in landing.verification}
    assert [{k: v for k, v in s.items() if k != "seconds"} for s in landing.stages] == \
        [{k: v for k, v in s.items() if k != "seconds"} for s in summary["stages"]]


def test_arrays_have_the_documented_shapes_and_dtypes(landing, scenario):
    n = int(round((scenario.tf + scenario.Tp) / scenario.dt))
    assert landing.states.shape == (n + 1, 6) and landing.states.dtype == np.float64
    assert landing.inputs.shape == (n, 2) and landing.inputs.dtype == np.float64
    assert landing.t.shape == (n + 1,)
    assert landing.t[1] == pytest.approx(scenario.dt)
    assert landing.trajectory.tf_index == int(round(scenario.tf / scenario.dt))
    assert set(landing.phases) >= {"stall_entry_s", "deep_stall_start_s", "stall_exit_s"}
    assert "verification (re-integrated inputs)" in landing.report()
    assert landing.verification["max_defect"] < 1e-6


def test_track_equals_the_app_run(aircraft, scenario, landing, app_landing, tmp_path):
    reference_csv, _, _ = app_landing
    subprocess.run([os.environ["PERCH_TRACK"], f"--reference={reference_csv}", "--runs=1",
                    "--seed=3", f"--out_dir={tmp_path}", "--minloglevel=2"], check=True)
    app_states = read_run_csv(tmp_path / "run_000.csv")
    run = perchland.track(aircraft, scenario, landing, seed=3)
    assert run.seed == 3 and run.tracked
    assert run.states.shape == app_states.shape
    assert np.max(np.abs(run.states - app_states)) <= 1e-12
    assert run.inputs.shape == (run.states.shape[0], 2)
    assert run.gusts.shape == (run.states.shape[0], 2)
    with open(tmp_path / "run_000.json") as f:
        assert run.requirements == json.load(f)["requirements"]


def test_monte_carlo_equals_the_app_summary(aircraft, scenario, landing, app_landing, tmp_path):
    reference_csv, _, _ = app_landing
    subprocess.run([os.environ["PERCH_TRACK"], f"--reference={reference_csv}", "--runs=4",
                    "--seed=5", "--threads=2", f"--out_dir={tmp_path}", "--minloglevel=2"],
                   check=True)
    with open(tmp_path / "summary.json") as f:
        app = json.load(f)
    summary, per_run = perchland.monte_carlo(aircraft, scenario, landing, runs=4, seed=5,
                                             threads=1)
    for key in ("runs", "tracked", "met_requirements", "final", "steps", "nmpc", "scenario"):
        assert summary[key] == app[key], key
    assert len(summary["per_run"]) == 4
    for mine, theirs in zip(summary["per_run"], app["per_run"]):
        for key in ("seed", "tracked", "met_requirements", "x", "z", "Va", "max_position_error"):
            assert mine[key] == theirs[key], key
    assert list(per_run["seed"]) == [5, 6, 7, 8]
    assert per_run["met_requirements"].dtype == np.bool_ and per_run["x"].dtype == np.float64
    assert int(per_run["met_requirements"].sum()) == summary["met_requirements"]


def test_initial_guess_from_a_result_or_arrays(aircraft, scenario, landing):
    moved = perchland.load_scenario()
    moved.x0 = scenario.x0 + 5.0
    from_result = perchland.generate(aircraft, moved, initial_guess=landing, threads=1)
    from_arrays = perchland.generate(aircraft, moved,
                                     initial_guess=(landing.states, landing.inputs), threads=1)
    assert from_result.feasible and from_arrays.feasible
    assert from_result.objective == from_arrays.objective


def test_cold_start_paths_are_options(aircraft, scenario, landing):
    direct = perchland.generate(aircraft, scenario, cold_start_paths=[perchland.ColdStartPath()])
    assert direct.feasible
    assert direct.objective > landing.objective  # the default paths find a lower optimum
    with pytest.raises(ValueError, match="cold_start_paths"):
        perchland.generate(aircraft, scenario,
                           cold_start_paths=[perchland.ColdStartPath(thrust_weight_factor=0.5)])
    # The restoration phase is a path's option; the nominal's direct solve never needs one.
    restoring = perchland.ColdStartPath(restoration_after=50)
    assert restoring.restoration_after == 50 and perchland.ColdStartPath().restoration_after is None
    assert "restoration_after=50" in repr(restoring)
    again = perchland.generate(aircraft, scenario, cold_start_paths=[restoring])
    assert again.objective == direct.objective
    with pytest.raises(ValueError, match="cold_start_paths"):
        perchland.generate(aircraft, scenario,
                           cold_start_paths=[perchland.ColdStartPath(restoration_after=-1)])


def test_interior_point_options_are_options(aircraft, scenario):
    solver = perchland.InteriorPointOptions()
    assert solver.second_order_correction_infeasibility == float("inf")  # always, by default
    assert solver.backtracking == perchland.InteriorPointOptions.Backtracking.HALVING
    assert solver.linear_solver == perchland.InteriorPointOptions.LinearSolver.RICCATI
    assert solver.kappa_tau == 0.2 and solver.armijo == 1e-4
    assert solver.restoration_after == 0 and solver.max_restorations == 5
    assert solver.validate() == ""
    solver.second_order_correction_infeasibility = 0.0  # as the continuation's steps
    solver.max_iterations = 2000
    o = perchland.GenerationOptions()
    o.solver = solver
    assert o.solver.second_order_correction_infeasibility == 0.0
    o.solver.stall_iterations = 7  # a reference into the options, not a copy
    assert o.solver.stall_iterations == 7
    direct = perchland.generate(aircraft, scenario, solver=solver,
                                cold_start_paths=[perchland.ColdStartPath()])
    assert direct.feasible
    solver.second_order_correction_infeasibility = -1.0
    assert "second_order_correction_infeasibility" in solver.validate()
    with pytest.raises(ValueError, match="second_order_correction_infeasibility"):
        perchland.generate(aircraft, scenario, solver=solver)


def test_with_wind_stretches_the_horizon_for_a_headwind(scenario):
    windy = scenario.with_wind(-1.0)
    assert windy.wind_us == -1.0
    assert windy.tf == pytest.approx(scenario.tf + scenario.headwind_stretch)
    assert scenario.with_wind(-1.0, stretch_for_headwind=False).tf == scenario.tf
    assert scenario.wind_us == 0.0  # a copy


def test_bad_files_raise_value_error_naming_them(tmp_path):
    with pytest.raises(ValueError, match="missing.yaml"):
        perchland.load_scenario(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("start: {x: -280, z: [oops\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        perchland.load_scenario(str(bad))
    with pytest.raises(perchland.InputError):
        perchland.load_aircraft(str(bad))


def test_bad_input_raises_value_error_with_the_library_message(aircraft, scenario, landing):
    broken = perchland.load_scenario()
    broken.x0 = float("nan")
    with pytest.raises(ValueError, match="start.x: non-finite value"):
        perchland.generate(aircraft, broken)
    with pytest.raises(ValueError, match="GenerationOptions::max_seconds"):
        perchland.generate(aircraft, scenario, max_seconds=-1.0)
    with pytest.raises(ValueError, match="unknown option 'max_second'"):
        perchland.generate(aircraft, scenario, max_second=1.0)
    with pytest.raises(ValueError, match=r"shape \(N \+ 1, 6\)"):
        perchland.generate(aircraft, scenario, initial_guess=(np.zeros((3, 5)), np.zeros((2, 2))))
    with pytest.raises(ValueError, match="GenerationResult, a Trajectory"):
        perchland.track(aircraft, scenario, 42)
    with pytest.raises(ValueError, match="seed"):
        perchland.track(aircraft, scenario, landing, seed=-1)
    with pytest.raises(ValueError, match="runs"):
        perchland.monte_carlo(aircraft, scenario, landing, runs=0)


def test_an_unreachable_net_is_a_status_not_an_exception(aircraft):
    far = perchland.load_scenario()
    far.x0 = -2000.0
    r = perchland.generate(aircraft, far)
    assert not r.feasible and r.status == "infeasible"
    assert "net unreachable" in r.reason


def test_the_gil_is_released_during_a_solve(aircraft, scenario):
    ticks = 0
    done = threading.Event()

    def solve():
        perchland.generate(aircraft, scenario, threads=1)
        done.set()

    worker = threading.Thread(target=solve)
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.005)
    worker.join()
    assert ticks > 20  # the main thread ran while the solve did (about 1 s)


def test_calls_from_several_threads_at_once_equal_the_serial_calls(aircraft, scenario, landing):
    # The GIL released in every solve: landings, closed loops and a Monte Carlo side by side on
    # four Python threads give exactly what the same calls give one after the other.
    moved = scenario.with_wind(0.0)
    moved.x0 = scenario.x0 + 5.0
    calls = [
        lambda: perchland.generate(aircraft, scenario, threads=1).states,
        lambda: perchland.generate(aircraft, moved, threads=1).states,
        lambda: perchland.track(aircraft, scenario, landing, seed=7).states,
        lambda: perchland.monte_carlo(aircraft, scenario, landing, runs=3, seed=2,
                                      threads=1)[1]["x"],
    ]
    serial = [call() for call in calls]
    results = [None] * len(calls)

    def run(i):
        results[i] = calls[i]()

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(calls))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for mine, theirs in zip(results, serial):
        assert np.array_equal(mine, theirs)


def test_faults_in_the_loop_equal_the_app_run(aircraft, scenario, landing, app_landing,
                                              tmp_path):
    reference_csv, _, _ = app_landing
    subprocess.run([os.environ["PERCH_TRACK"], f"--reference={reference_csv}", "--runs=1",
                    "--seed=2", "--faults=nmpc_failure=0.05,measurement_missing=0.05,burst=2",
                    f"--out_dir={tmp_path}", "--minloglevel=2"], check=True)
    run = perchland.track(aircraft, scenario, landing, seed=2,
                          faults={"nmpc_failure": 0.05, "measurement_missing": 0.05,
                                  "burst_steps": 2})
    assert np.max(np.abs(run.states - read_run_csv(tmp_path / "run_000.csv"))) <= 1e-12
    with open(tmp_path / "run_000.json") as f:
        assert run.faults == json.load(f)["faults"]
    assert run.faults["nmpc_failures"] > 0 and run.faults["measurements_missing"] > 0
    assert np.all(np.isfinite(run.inputs))
    with pytest.raises(ValueError, match="faults: unknown key"):
        perchland.track(aircraft, scenario, landing, faults={"nmpc": 0.1})
    with pytest.raises(ValueError, match="nmpc_failure"):
        perchland.track(aircraft, scenario, landing, faults={"nmpc_failure": 2.0})


def test_default_headwind_plan_is_data_that_ends_at_the_scenario(scenario):
    windy = scenario.with_wind(-3.0)
    plan = perchland.default_headwind_plan(windy)
    assert plan.validate() == ""
    assert len(plan.paths) >= 1
    for path in plan.paths:
        end = path.end()
        assert end.wind_us == pytest.approx(-3.0)
        assert end.tf == pytest.approx(windy.tf)
    assert "u_s to -3" in plan.describe()
    assert perchland.default_headwind_plan(scenario).paths == []  # calm: nothing to continue


def test_a_plan_built_in_python_runs_as_the_librarys_own(aircraft, scenario, landing):
    windy = scenario.with_wind(-0.5)
    library = perchland.plan_from_landing(windy, landing, 0.0)
    mine = perchland.ContinuationPlan()
    first = library.paths[0].legs[0].rule
    at_fixed_tf = perchland.ContinuationLeg(
        perchland.ContinuationQuantity.WIND, 0.0, -0.5,
        rule=perchland.ContinuationStepRule(step=0.5, min_step=first.min_step))
    tf_over = perchland.ContinuationLeg(
        perchland.ContinuationQuantity.FINAL_TIME, scenario.tf, windy.tf,
        rule=library.paths[0].legs[1].rule)
    mine.paths = [perchland.ContinuationPath(
        start=perchland.ContinuationPoint(0.0, scenario.tf),
        start_kind=perchland.ContinuationStartKind.GIVEN_LANDING,
        start_landing=landing.trajectory, legs=[at_fixed_tf, tf_over])]
    mine.end_excursion_wind = library.end_excursion_wind
    assert mine.validate() == ""
    assert mine.describe() == library.describe()

    ours = perchland.generate(aircraft, windy, continuation_plan=mine,
                              cold_start_after_continuation=False)
    theirs = perchland.generate(aircraft, windy, continuation_plan=library,
                                cold_start_after_continuation=False)
    assert ours.feasible and ours.verification["max_defect"] < 1e-6
    assert ours.objective == theirs.objective  # the same plan, the same iterates
    assert [s["name"] for s in ours.stages] == ["horizon_continuation"]
    assert ours.iterations == sum(s["iterations"] for s in ours.stages) > 0


def test_a_plan_that_does_not_chain_raises_value_error_naming_the_leg(aircraft, scenario):
    plan = perchland.ContinuationPlan()
    plan.paths = [perchland.ContinuationPath(
        start=perchland.ContinuationPoint(0.0, scenario.tf),
        legs=[perchland.ContinuationLeg(perchland.ContinuationQuantity.WIND, -1.0, -0.5)])]
    assert "leg 0" in plan.validate()
    with pytest.raises(ValueError, match="continuation_plan.*leg 0"):
        perchland.generate(aircraft, scenario.with_wind(-0.5), continuation_plan=plan)
    short = (np.zeros((3, 6)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="spans 0.2 s; at 0 m/s it should span"):
        perchland.plan_from_landing(scenario.with_wind(-1.0), short, 0.0)
    with pytest.raises(ValueError, match="warm start"):
        perchland.plan_from_landing(scenario, short, 0.0)
    with pytest.raises(ValueError, match="headwinds or calm"):
        perchland.plan_from_landing(scenario.with_wind(1.0), short, 0.0)


def test_a_plan_from_a_reference_csv_starts_at_the_t_f_of_its_wind(scenario, app_landing):
    path, states, _ = app_landing
    plan = perchland.plan_from_landing(scenario.with_wind(-1.0), path, 0.0)
    start = plan.paths[0]
    assert start.start.tf == pytest.approx(scenario.tf)
    assert start.start_landing.tf_index == round(scenario.tf / scenario.dt)
    np.testing.assert_allclose(start.start_landing.states, states, atol=1e-12)
    with pytest.raises(ValueError, match="spans 24.5 s"):  # a calm landing labelled -0.5 m/s
        perchland.plan_from_landing(scenario.with_wind(-1.0), path, -0.5)


def test_lists_and_optionals_of_a_plan_read_as_copies(scenario, landing):
    plan = perchland.plan_from_landing(scenario.with_wind(-1.0), landing, 0.0)
    path = plan.paths[0]
    plan.paths = []  # the copy read before stays whole
    assert path.start.tf == pytest.approx(scenario.tf)
    assert path.start_landing.states.shape == landing.states.shape
    leg = perchland.ContinuationLeg(perchland.ContinuationQuantity.WIND, 0.0, -1.0,
                                    l_retry=perchland.ContinuationStepRule(step=0.5))
    retry = leg.l_retry
    leg.l_retry = None
    assert retry.step == 0.5 and leg.l_retry is None
    path.legs = path.legs + [leg]  # lists are assigned whole
    assert path.legs[-1].to == -1.0


def test_a_guess_or_start_landing_that_does_not_fit_is_refused(aircraft, scenario, landing):
    with pytest.raises(ValueError, match="initial_guess spans 24.5 s"):
        perchland.generate(aircraft, scenario.with_wind(-0.5), initial_guess=landing)
    plan = perchland.plan_from_landing(scenario.with_wind(-1.0), landing, 0.0)
    path = plan.paths[0]
    path.start_landing = perchland.Trajectory(landing.states, landing.inputs, scenario.dt, 0)
    plan.paths = [path]
    assert "start_landing needs a grid" in plan.validate()


def test_replan_from_a_state_in_flight_starts_there_and_lands(aircraft, scenario, landing):
    k = 50
    state = np.array(landing.states[k])
    state[1] += 0.5  # half a metre low
    plan = perchland.replan(aircraft, scenario, landing, now=k * scenario.dt, state=state,
                            input=landing.inputs[k], wind_us=-0.25)
    assert plan.feasible, plan.reason
    assert np.allclose(plan.states[0], state, rtol=0, atol=0)
    assert plan.trajectory.tf_index == landing.trajectory.tf_index - k


def test_replan_refuses_bad_input(aircraft, scenario, landing):
    with pytest.raises(ValueError, match="not before the plan's t_f"):
        perchland.replan(aircraft, scenario, landing, now=40.0, state=landing.states[0],
                         input=landing.inputs[0])
    with pytest.raises(ValueError, match="must be finite"):
        perchland.replan(aircraft, scenario, landing, now=1.0,
                         state=[float("nan")] * 6, input=landing.inputs[10])


def test_a_plant_apart_from_the_model_equals_the_app_run(aircraft, landing, app_landing,
                                                         tmp_path):
    reference_csv, _, _ = app_landing
    subprocess.run([os.environ["PERCH_TRACK"], f"--reference={reference_csv}", "--runs=1",
                    "--seed=2", "--wind_error=-0.25", "--mismatch=lift=0.9",
                    "--sensor_noise=1", "--estimate", f"--out_dir={tmp_path}",
                    "--minloglevel=2"], check=True)
    app_states = read_run_csv(tmp_path / "run_000.csv")
    s = perchland.load_scenario()
    assert s.plant.is_model()
    plant = s.plant
    plant.wind_error_us = -0.25
    mismatch = plant.mismatch
    mismatch.lift = 0.9
    plant.mismatch = mismatch
    sensors = plant.sensors
    sensors.noise = perchland.default_sensor_noise()
    plant.sensors = sensors
    s.plant = plant
    assert not s.plant.is_model() and s.plant.validate() == []
    run = perchland.track(aircraft, s, landing.trajectory, seed=2, estimate=True)
    assert np.max(np.abs(run.states - app_states)) <= 1e-12
    assert run.wind.shape == (run.states.shape[0], 4)
    assert np.all(run.wind[:, 0] == -0.25)
    assert abs(run.wind[-1, 2] + 0.25) < 0.3
    assert run.scale_estimates.shape == (run.states.shape[0], 3)
    assert np.all(run.scale_estimates == 1.0)  # the default filter holds them
    assert run.outcome in ("landed", "missed")


def test_replan_and_abort_in_a_tailwind_past_the_last_feasible_one(aircraft, landing):
    s = perchland.load_scenario()
    plant = s.plant
    plant.wind_error_us = 2.0
    s.plant = plant
    run = perchland.track(aircraft, s, landing, seed=1, estimate=True, replan=True, abort=True)
    assert run.outcome == "aborted"
    assert run.abort["safe"] and run.abort["t"] <= s.tf - 2.0
    assert len(run.replans) >= 1 and set(run.replans[0]) >= {"t", "status", "handed_over"}


def _mismatched_scenario(**scales):
    # The default scenario with the plant's coefficients scaled (ModelMismatch fields) and the
    # documented sensor noise.
    s = perchland.load_scenario()
    plant = s.plant
    mismatch = plant.mismatch
    for name, value in scales.items():
        setattr(mismatch, name, value)
    plant.mismatch = mismatch
    sensors = plant.sensors
    sensors.noise = perchland.default_sensor_noise()
    plant.sensors = sensors
    s.plant = plant
    return s


def test_offset_free_filter_estimates_the_drag_and_predicts_the_arrival(aircraft, landing):
    s = _mismatched_scenario(drag=1.1)
    run = perchland.track(aircraft, s, landing, seed=2, gusts=False, estimate="offset_free",
                          abort=True)
    assert abs(run.scale_estimates[-1, 1] - 1.1) < 0.03
    assert run.predicted_arrival is not None
    # From the decision point, 2 s (20 steps) before t_f, or the late one 1 s before it.
    assert run.predicted_arrival["steps"] in (10, 20) and len(run.predicted_arrival["state"]) == 6
    assert run.outcome in ("landed", "aborted", "missed")
    with pytest.raises(ValueError, match="estimate"):
        perchland.track(aircraft, s, landing, estimate="yes")


def test_a_bad_plant_is_refused_with_its_key(aircraft, landing):
    s = perchland.load_scenario()
    plant = s.plant
    plant.actuator.time_constant = -1.0  # a copy: assign the whole section
    actuator = plant.actuator
    actuator.time_constant = -1.0
    plant.actuator = actuator
    s.plant = plant
    with pytest.raises(ValueError, match="plant.actuator.time_constant"):
        perchland.track(aircraft, s, landing, seed=1)


def test_replan_and_abort_settings_reach_the_loop(aircraft, landing):
    s = perchland.load_scenario()
    plant = s.plant
    plant.wind_error_us = -0.5
    sensors = plant.sensors
    sensors.noise = perchland.default_sensor_noise()
    plant.sensors = sensors
    s.plant = plant
    # wind_persistence: the first re-plan waits until the estimate has been 0.2 m/s off the
    # plan's wind for 1 s (from the run's wind columns: the plant's, then the estimate).
    run = perchland.track(aircraft, s, landing, seed=3, estimate=True, replan=True,
                          replan_settings={"wind_persistence": 1.0, "max_seconds": 1.5})
    off = np.hypot(run.wind[:, 2] - s.wind_us, run.wind[:, 3] - s.wind_ws) > 0.2
    first = run.t[np.argmax(off)]
    assert off.any() and len(run.replans) >= 1
    assert run.replans[0]["t"] >= max(first + 1.0, 1.0) - 1e-9
    at_once = perchland.track(aircraft, s, landing, seed=3, estimate=True, replan=True)
    assert at_once.replans[0]["t"] < run.replans[0]["t"]
    # arrival_airspeed_margin: a margin wider than the nominal arrival's distance to the limit
    # aborts it at the decision point.
    calm = perchland.load_scenario()
    margin = perchland.track(aircraft, calm, landing, seed=1, gusts=False, abort=True,
                             abort_settings={"arrival_airspeed_margin": 1.0})
    assert margin.outcome == "aborted"
    assert "margin" in margin.abort["reason"]
    assert margin.abort["t"] == pytest.approx(calm.tf - 1.0)  # the late decision point
    earlier = perchland.track(aircraft, calm, landing, seed=1, gusts=False, abort=True,
                              abort_settings={"arrival_airspeed_margin": 1.0,
                                              "decision_before_tf": 3.0,
                                              "late_decision_before_tf": 0.0})
    assert earlier.abort["t"] == pytest.approx(calm.tf - 3.0)
    either = perchland.track(aircraft, calm, landing, seed=1, gusts=False, abort=True,
                             abort_settings={"arrival_airspeed_margin": 1.0,
                                             "early_prediction_aborts": True,
                                             "late_decision_before_tf": 0.5})
    assert either.abort["t"] == pytest.approx(calm.tf - 2.0)
    # arrival_height_margin: wider than half the net's opening, every arrival is on its edge.
    high = perchland.track(aircraft, calm, landing, seed=1, gusts=False, abort=True,
                           abort_settings={"arrival_height_margin": 2.0})
    assert high.outcome == "aborted"
    assert "net's edge" in high.abort["reason"]
    with pytest.raises(ValueError, match="replan_settings: unknown key"):
        perchland.track(aircraft, calm, landing, replan_settings={"threshold": 0.1})
    with pytest.raises(ValueError, match="arrival_airspeed_margin"):
        perchland.track(aircraft, calm, landing, abort_settings={"arrival_airspeed_margin": -1})
    with pytest.raises(ValueError, match="arrival_height_margin"):
        perchland.track(aircraft, calm, landing, abort_settings={"arrival_height_margin": -1})
    with pytest.raises(ValueError, match="decision_before_tf"):
        perchland.track(aircraft, calm, landing, abort_settings={"decision_before_tf": -1})


def test_estimator_settings_reach_the_filter(aircraft, landing):
    # A -1 m/s wind change at 10 s, gust-free: the default filter detects it once (after 10 s)
    # and follows it sooner than with the detection off, which detects nothing.
    s = perchland.load_scenario()
    plant = s.plant
    plant.wind_changes = [perchland.WindChange(10.0, us=-1.0)]
    sensors = plant.sensors
    sensors.noise = perchland.default_sensor_noise()
    plant.sensors = sensors
    s.plant = plant
    on = perchland.track(aircraft, s, landing, seed=1, gusts=False, estimate=True)
    off = perchland.track(aircraft, s, landing, seed=1, gusts=False, estimate=True,
                          estimator_settings={"wind_change_window": 0.0})
    assert on.wind_changes.shape == on.t.shape
    assert on.wind_changes[-1] == 1 and off.wind_changes[-1] == 0
    assert on.t[np.argmax(on.wind_changes > 0)] > 10.0
    k = np.argmin(np.abs(on.t - 12.5))
    error_on = abs(on.wind[k, 2] - on.wind[k, 0])
    error_off = abs(off.wind[k, 2] - off.wind[k, 0])
    assert error_on < 0.2 < 0.3 < error_off
    with pytest.raises(ValueError, match="estimator_settings: unknown key"):
        perchland.track(aircraft, s, landing, estimator_settings={"window": 1.0})
    with pytest.raises(ValueError, match="wind_change_window"):
        perchland.track(aircraft, s, landing, estimate=True,
                        estimator_settings={"wind_change_window": -1.0})


def test_model_monitor_judges_a_moment_mismatch(aircraft, landing):
    # A plant whose pitching moment is 20 % above the model's: the filter's model monitor
    # judges the model off within seconds (the estimate handed out stays the default
    # filter's: scale factors 1); with the monitor off it judges nothing.
    s = _mismatched_scenario(moment=1.2)
    on = perchland.track(aircraft, s, landing, seed=1, estimate=True)
    off = perchland.track(aircraft, s, landing, seed=1, estimate=True,
                          estimator_settings={"model_monitor_gate": 0.0})
    assert 2.0 <= on.model_mismatch_t <= 4.0
    assert off.model_mismatch_t == -1.0
    assert np.all(on.scale_estimates == 1.0)
    with pytest.raises(ValueError, match="model_monitor_gate"):
        perchland.track(aircraft, s, landing, estimate=True,
                        estimator_settings={"model_monitor_gate": -1.0})
