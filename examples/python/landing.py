#!/usr/bin/env python3
"""One deep-stall perch landing from Python: generate it, fly it once in gusts, plot both.

    PYTHONPATH=build/python python3 examples/python/landing.py [--out landing.png] [--wind -1]
"""
import argparse
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import perchland  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="landing.png", help="figure file")
    parser.add_argument("--wind", type=float, default=0.0, help="steady wind u_s [m/s]")
    parser.add_argument("--seed", type=int, default=1, help="gust seed of the flight")
    args = parser.parse_args()

    aircraft = perchland.load_aircraft()
    scenario = perchland.load_scenario()
    if args.wind:
        scenario = scenario.with_wind(args.wind)
    landing = perchland.generate(aircraft, scenario, max_seconds=600)
    print(landing.brief_report())
    if not landing.feasible:
        raise SystemExit(f"no landing: {landing.reason}")
    flight = perchland.track(aircraft, scenario, landing, seed=args.seed)
    print(flight)

    fig, (path, aoa, inputs) = plt.subplots(3, 1, figsize=(8, 9), constrained_layout=True)
    path.plot(landing.states[:, 0], -landing.states[:, 1], label="reference")
    path.plot(flight.states[:, 0], -flight.states[:, 1], "--", label=f"NMPC, gust seed {args.seed}")
    lo, hi = scenario.net_z
    path.plot([scenario.net_x, scenario.net_x], [-lo, -hi], "k", lw=4, label="net")
    path.set(xlabel="x [m]", ylabel="altitude -z [m]", title=f"J = {landing.objective:.2f}")
    path.legend()
    aoa.plot(flight.t, [math.degrees(a) for a in flight.alpha])
    aoa.set(xlabel="t [s]", ylabel="angle of attack [deg]")
    inputs.plot(landing.t[:-1], [math.degrees(d) for d in landing.inputs[:, 0]], label="delta_e [deg]")
    inputs.plot(landing.t[:-1], 100 * landing.inputs[:, 1], label="delta_t [%]")
    inputs.set(xlabel="t [s]")
    inputs.legend()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
