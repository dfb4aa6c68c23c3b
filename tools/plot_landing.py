#!/usr/bin/env python3
"""Figures of a perchland landing, read from the files the apps write (nothing recomputed).

  plot_landing.py --generate out/generate [--track out/track] --out out/figures

--generate: a perch_generate output directory (reference.csv, summary.json).
--track:    a perch_track output directory (run_NNN.csv, summary.json), optional.
Writes PNG files into --out and prints their paths.
"""
import argparse
import csv
import glob
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon
except ImportError:  # pragma: no cover - reported to the user
    sys.stderr.write("plot_landing.py: matplotlib is missing; install it with\n"
                     "  apt-get install python3-matplotlib\n")
    sys.exit(3)

DEG = 180.0 / math.pi
PHASE_COLOURS = {  # the paper's background colours
    "transition to stall": "#fff3b0",
    "stall to deep stall": "#f4a6a6",
    "stable deep stall": "#d9534f",
    "deep-stall recovery": "#b8e0b0",
    "perch": "#b0cff0",
}


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    cols = {}
    for key in rows[0]:
        try:
            cols[key] = [float(r[key]) for r in rows]
        except ValueError:
            cols[key] = [r[key] for r in rows]
    return cols


def phase_spans(summary, t_end):
    """(start, end, name) spans from the phase times in a generation summary.json."""
    p = summary.get("phases", {})
    entry, ds0, ds1, exit_ = (p.get("stall_entry_s", -1), p.get("deep_stall_start_s", -1),
                              p.get("deep_stall_end_s", -1), p.get("stall_exit_s", -1))
    spans = []
    if entry is None or entry < 0:
        return spans
    spans.append((0.0, entry, "transition to stall"))
    if ds0 is not None and ds0 >= 0:
        spans.append((entry, ds0, "stall to deep stall"))
        spans.append((ds0, ds1, "stable deep stall"))
        rec_end = exit_ if exit_ is not None and exit_ >= 0 else t_end
        spans.append((ds1, rec_end, "deep-stall recovery"))
        if exit_ is not None and exit_ >= 0:
            spans.append((exit_, t_end, "perch"))
    return spans


def shade(ax, spans):
    for a, b, name in spans:
        ax.axvspan(a, b, color=PHASE_COLOURS[name], alpha=0.45, lw=0, label=name)


def aircraft_outline(x, h, theta, delta_e, size):
    """Polygons of a side-view silhouette at (x, h): fuselage + wing, and the elevator."""
    c, s = math.cos(theta), math.sin(theta)

    def tr(px, py):
        return (x + size * (c * px - s * py), h + size * (s * px + c * py))

    body = [tr(0.55, 0.0), tr(0.35, 0.06), tr(-0.45, 0.04), tr(-0.5, 0.2), tr(-0.58, 0.2),
            tr(-0.55, -0.03), tr(0.35, -0.06)]
    # Elevator hinged at the tail, deflected by delta_e (positive trailing edge down).
    hx, hy = -0.52, 0.0
    ce, se = math.cos(-delta_e), math.sin(-delta_e)
    flap = [tr(hx, hy), tr(hx - 0.18 * ce, hy - 0.18 * se), tr(hx - 0.18 * ce, hy - 0.18 * se - 0.02)]
    return body, flap


def plot_trajectory(ref, run, summary, out):
    fig, ax = plt.subplots(figsize=(12, 6))
    t = ref["t"]
    spans = phase_spans(summary, t[-1])
    # Reference coloured by phase, dashed; tracked solid.
    def phase_of(tt):
        for a, b, name in spans:
            if a <= tt <= b:
                return name
        return None
    for i in range(len(t) - 1):
        name = phase_of(t[i])
        ax.plot(ref["x"][i:i + 2], [-z for z in ref["z"][i:i + 2]], "--",
                color=PHASE_COLOURS.get(name, "grey") if name else "grey", lw=2.5)
    if run:
        ax.plot(run["x"], [-z for z in run["z"]], "-", color="k", lw=1.0, label="tracked (run 0)")
    size = 6.0
    for i in range(0, len(t), 3):  # every 0.3 s
        body, flap = aircraft_outline(ref["x"][i], -ref["z"][i], ref["theta"][i],
                                      ref["delta_e"][i], size)
        ax.add_patch(Polygon(body, closed=True, fc="#555555", ec="k", lw=0.3, alpha=0.7))
        ax.add_patch(Polygon(flap, closed=True, fc="red", ec="red", lw=0.6))
    ax.plot([0, 0], [1.7, 4.7], color="green", lw=4, label="net")
    for name, colour in PHASE_COLOURS.items():
        ax.plot([], [], color=colour, lw=4, label=name)
    ax.plot([], [], "--", color="grey", label="reference")
    ax.set_xlabel("x [m] (towards the net)")
    ax.set_ylabel("altitude h = -z [m]")
    ax.set_title("Deep-stall + perch landing: silhouettes every 0.3 s (pitch; elevator in red)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_series(ref, run, summary, out, panels, title):
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 2.6 * len(panels)), sharex=True)
    spans = phase_spans(summary, ref["t"][-1])
    for ax, (key, scale, label) in zip(axes, panels):
        shade(ax, spans)
        ax.plot(ref["t"], [scale * v for v in ref[key]], "--", color="k", lw=1.2, label="reference")
        if run and key in run:
            ax.plot(run["t"], [scale * v for v in run[key]], "-", color="tab:blue", lw=1.0,
                    label="tracked (run 0)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    handles, labels = axes[0].get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    axes[0].legend(uniq.values(), uniq.keys(), fontsize=7, ncol=4, loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_corridors(ref, runs, track_summary, gen_summary, out):
    c = track_summary.get("corridors") if track_summary else None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5))
    xs = [x for x in ref["x"] if x >= -12]
    lo_x = min(xs) if xs else -12
    if c:
        xx = [lo_x + i * (0 - lo_x) / 50 for i in range(51)] + [0.5]
        floor = [c["z_floor"] + c["z_slope"] * x if x < 0 else c["z_floor"] for x in xx]
        a1.plot(xx, [-f for f in floor], color="red",
                label="line of sight: h <= %.1f - %.4f x" % (-c["z_floor"], c["z_slope"]))
        a1.axhline(-c["z_ceiling"], color="red", ls=":", label="h >= %.1f" % -c["z_ceiling"])
        va = [c["va_max"] + c["va_slope"] * x if x < 0 else c["va_max"] for x in xx]
        a2.plot(xx, va, color="red", label="airspeed corridor")
        a2.axhline(c["success_airspeed"], color="green", ls=":", label="success Va")
    for run in runs:
        sel = [i for i, x in enumerate(run["x"]) if x >= lo_x]
        a1.plot([run["x"][i] for i in sel], [-run["z"][i] for i in sel], color="tab:blue", lw=0.4,
                alpha=0.5)
        a2.plot([run["x"][i] for i in sel], [run["Va"][i] for i in sel], color="tab:blue", lw=0.4,
                alpha=0.5)
    sel = [i for i, x in enumerate(ref["x"]) if x >= lo_x]
    a1.plot([ref["x"][i] for i in sel], [-ref["z"][i] for i in sel], "k--", lw=1.5, label="reference")
    a2.plot([ref["x"][i] for i in sel], [ref["Va"][i] for i in sel], "k--", lw=1.5, label="reference")
    ts = gen_summary.get("terminal_set", {})
    if ts.get("z"):
        zlo, zhi = ts["z"]
        a1.fill_between([0, 0.5], [-zhi, -zhi], [-zlo, -zlo], color="orange", alpha=0.3,
                        label="X_f / X_g2 height")
    a1.plot([0, 0], [1.7, 4.7], color="green", lw=4, label="net")
    a1.set_xlabel("x [m]")
    a1.set_ylabel("altitude h [m]")
    a1.set_title("Position near the net (tracked runs in blue)")
    a2.set_xlabel("x [m]")
    a2.set_ylabel("Va [m/s]")
    a2.set_title("Airspeed near the net")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_gusts(runs, out):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 5), sharex=True)
    for run in runs:
        a1.plot(run["t"], run["gust_u"], lw=0.3, alpha=0.5)
        a2.plot(run["t"], run["gust_w"], lw=0.3, alpha=0.5)
    a1.set_ylabel("u_g [m/s]")
    a2.set_ylabel("w_g [m/s]")
    a2.set_xlabel("t [s]")
    a1.set_title("Bounded Dryden gusts of all %d Monte Carlo runs" % len(runs))
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def read_study(sweep_dir):
    with open(os.path.join(sweep_dir, "study.csv"), newline="") as f:
        return list(csv.DictReader(f))


def plot_wind_family(sweep_dir, out):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    cmap = plt.get_cmap("viridis")
    rows = read_study(sweep_dir)
    for i, row in enumerate(rows):
        path = os.path.join(sweep_dir, "cases", row["label"], "reference.csv")
        if not os.path.exists(path):
            continue
        ref = read_csv(path)
        colour = cmap(i / max(1, len(rows) - 1))
        label = "u_s = %+.1f m/s" % float(row["wind_us"])
        a1.plot(ref["t"], [DEG * v for v in ref["alpha"]], color=colour, label=label)
        a2.plot(ref["t"], [DEG * v for v in ref["theta"]], color=colour, label=label)
    infeasible = [r["wind_us"] for r in rows if r["status"] not in ("converged", "feasible")]
    a1.set_title("AoA and pitch for constant winds (infeasible: %s)" % (", ".join(infeasible) or "none"))
    a1.set_ylabel("alpha [deg]")
    a2.set_ylabel("theta [deg]")
    a2.set_xlabel("t [s]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_wind_free_vs_fixed(fixed_dir, free_dir, out):
    """J, t_f and the largest pitch per wind: the fixed t_f (stretched for headwinds) beside
    the free one (perch_sweep --study=wind --tf=free)."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for sweep_dir, name, marker in ((fixed_dir, "fixed t_f", "o"), (free_dir, "free t_f", "s")):
        rows = [r for r in read_study(sweep_dir) if r["status"] in ("converged", "feasible")]
        us = [float(r["wind_us"]) for r in rows]
        axes[0].plot(us, [float(r["objective"]) for r in rows], marker=marker, label=name)
        axes[1].plot(us, [float(r["tf"]) for r in rows], marker=marker, label=name)
        if rows and "max_pitch_deg" in rows[0]:
            axes[2].plot(us, [float(r["max_pitch_deg"]) for r in rows], marker=marker,
                         label=name + ": largest pitch")
            axes[2].plot(us, [float(r["max_flown_away_m"]) for r in rows], marker=marker,
                         linestyle="--", label=name + ": flown away [m]")
    for a, title in zip(axes, ("J", "t_f [s]", "largest pitch [deg] / flown away from the net [m]")):
        a.set_title(title, fontsize=10)
        a.set_xlabel("u_s [m/s] (negative: headwind)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_start_bundle(sweep_dir, out):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [2, 1]})
    rows = read_study(sweep_dir)
    for row in rows:
        path = os.path.join(sweep_dir, "cases", row["label"], "reference.csv")
        if os.path.exists(path):
            ref = read_csv(path)
            a1.plot(ref["x"], [-z for z in ref["z"]], color="tab:blue", lw=0.4, alpha=0.6)
    ok = [r for r in rows if r["status"] in ("converged", "feasible")]
    bad = [r for r in rows if r not in ok]
    a2.scatter([float(r["x0"]) for r in ok], [-float(r["z0"]) for r in ok], marker="o",
               color="tab:green", label="feasible (%d)" % len(ok))
    a2.scatter([float(r["x0"]) for r in bad], [-float(r["z0"]) for r in bad], marker="x",
               color="red", s=60, label="infeasible (%d)" % len(bad))
    a1.plot([0, 0], [1.7, 4.7], color="green", lw=4)
    a1.set_xlabel("x [m]")
    a1.set_ylabel("altitude h [m]")
    a1.set_title("Landings from the %d start positions" % len(rows))
    a2.set_xlabel("x0 [m]")
    a2.set_ylabel("h0 [m]")
    a2.set_title("Start grid")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_turbulence(sweep_dir, out):
    """Met share against driving-noise std, with the Wilson 95 % intervals, clip on and off."""
    with open(os.path.join(sweep_dir, "summary.json")) as f:
        levels = json.load(f)["levels"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for clipped, colour, marker, shift in ((True, "tab:blue", "o", -0.006),
                                           (False, "tab:red", "s", 0.006)):
        rows = sorted((l for l in levels if (l["clip"] is not None) == clipped),
                      key=lambda l: l["std"])
        if not rows:
            continue
        std = [l["std"] + shift for l in rows]  # shifted apart so both bars show
        met = [100.0 * l["met_fraction"] for l in rows]
        lo = [m - 100.0 * l["met_ci95"][0] for m, l in zip(met, rows)]
        hi = [100.0 * l["met_ci95"][1] - m for m, l in zip(met, rows)]
        label = ("gusts clipped to +-%.2g m/s" % rows[0]["clip"]) if clipped else "clip lifted"
        ax.errorbar(std, met, yerr=[lo, hi], color=colour, marker=marker, capsize=4,
                    label=label)
    ax.axvline(0.5, color="grey", ls=":", lw=1)
    ax.text(0.505, 0.03, " paper's level", transform=ax.get_xaxis_transform(),
            va="bottom", fontsize=8, color="grey")
    ax.set_xlabel("driving-noise standard deviation")
    ax.set_ylabel("runs meeting the success test [%]")
    ax.set_title("Tracking margin against gust intensity (%d runs per level, 95 %% intervals)"
                 % levels[0]["runs"])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


ROBUSTNESS_PANELS = [
    ("wind_error", "steady wind error [m/s]"), ("wind_change_at_5", "wind change at 5 s [m/s]"),
    ("wind_change_at_10", "wind change at 10 s [m/s]"),
    ("wind_change_at_15", "wind change at 15 s [m/s]"), ("lift", "lift scale"),
    ("drag", "drag scale"), ("moment", "pitching-moment scale"), ("mass", "mass scale"),
    ("inertia", "inertia scale"), ("propeller", "propeller scale"),
    ("sensor_noise", "sensor noise [x default]"), ("turbulence", "gust driving-noise std"),
]


def plot_robustness(sweep_dir, out):
    """Landed and missed shares against each factor, re-planning off and on, 95 % intervals."""
    with open(os.path.join(sweep_dir, "summary.json")) as f:
        summary = json.load(f)
    points = summary["points"]
    panels = [p for p in ROBUSTNESS_PANELS if any(q["factor"] == p[0] for q in points)]
    cols = 4
    rows = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(16, max(3.4 * rows, 5.0)), squeeze=False)
    for ax, (factor, label) in zip(axes.flat, panels):
        for replanning, colour, shift in ((False, "tab:blue", -0.01), (True, "tab:red", 0.01)):
            sel = sorted((q for q in points
                          if q["factor"] == factor and q["replanning"] == replanning),
                         key=lambda q: q["value"])
            if not sel:
                continue
            span = max(q["value"] for q in sel) - min(q["value"] for q in sel) or 1.0
            x = [q["value"] + shift * span for q in sel]
            for key, style, name in (("landed", "-o", "landed"), ("missed", ":x", "missed")):
                frac = [100.0 * q[key] / q["runs"] for q in sel]
                # Clamped at 0: at 0 or 100 % the interval's end can sit a rounding past it.
                lo = [max(0.0, f - 100.0 * q[key + "_ci95"][0]) for f, q in zip(frac, sel)]
                hi = [max(0.0, 100.0 * q[key + "_ci95"][1] - f) for f, q in zip(frac, sel)]
                ax.errorbar(x, frac, yerr=[lo, hi], fmt=style, color=colour, capsize=3,
                            ms=4, lw=1, label="%s, re-planning %s" % (name,
                                                                       "on" if replanning else "off"))
        ax.set_xlabel(label)
        ax.set_ylim(-5, 105)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    axes[0][0].set_ylabel("runs [%]")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Robustness: the closed loop on its sensors (%d runs per point, 95 %% intervals;"
                 " aborted = the rest)" % summary["runs_per_level"])
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def plot_wind_estimate(runs, out):
    """The estimator's steady-wind error (estimate minus the plant's) over time, every run; with
    the filter's standard deviation (wind_*_std), the band +-1 sigma it claims beside the runs'
    root-mean-square error at each time (a filter that claims less than it makes is
    overconfident)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharex=True)
    for ax, key, name in zip(axes, ("us", "ws"), ("u_s", "w_s")):
        by_t = {}
        claimed = {}
        for run in runs:
            error = [e - t for e, t in zip(run["wind_%s_est" % key], run["wind_%s" % key])]
            ax.plot(run["t"], error, lw=0.5, alpha=0.5)
            for i, t in enumerate(run["t"]):
                by_t.setdefault(round(t, 6), []).append(error[i])
                if "wind_%s_std" % key in run:
                    claimed.setdefault(round(t, 6), []).append(run["wind_%s_std" % key][i])
        ts = sorted(t for t in by_t if len(by_t[t]) == len(runs))
        rms = [math.sqrt(sum(e * e for e in by_t[t]) / len(by_t[t])) for t in ts]
        ax.plot(ts, rms, "k-", lw=1.8, label="RMS error over the runs")
        ax.plot(ts, [-r for r in rms], "k-", lw=1.8)
        if claimed:
            sigma = [sum(claimed[t]) / len(claimed[t]) for t in ts]
            ax.plot(ts, sigma, "r--", lw=1.8, label="filter's own sigma")
            ax.plot(ts, [-v for v in sigma], "r--", lw=1.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("%s estimate - true [m/s]" % name)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle("Wind estimate error, %d runs" % len(runs))
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generate", required=True)
    ap.add_argument("--track")
    ap.add_argument("--wind_sweep", help="perch_sweep --study=wind output directory")
    ap.add_argument("--wind_sweep_free",
                    help="perch_sweep --study=wind --tf=free output directory (beside --wind_sweep)")
    ap.add_argument("--start_sweep", help="perch_sweep --study=start output directory")
    ap.add_argument("--turbulence", help="perch_sweep --study=turbulence output directory")
    ap.add_argument("--robustness", help="perch_sweep --study=robustness output directory")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    ref = read_csv(os.path.join(args.generate, "reference.csv"))
    with open(os.path.join(args.generate, "summary.json")) as f:
        gen = json.load(f)
    runs, track = [], None
    if args.track:
        runs = [read_csv(p) for p in sorted(glob.glob(os.path.join(args.track, "run_*.csv")))]
        with open(os.path.join(args.track, "summary.json")) as f:
            track = json.load(f)
    run0 = runs[0] if runs else None
    written = []

    def out(name):
        p = os.path.join(args.out, name)
        written.append(p)
        return p

    plot_trajectory(ref, run0, gen, out("trajectory.png"))
    plot_series(ref, run0, gen, out("inputs.png"),
                [("delta_e", DEG, "delta_e [deg]"), ("delta_t", 1.0, "delta_t [-]")], "Inputs")
    plot_series(ref, run0, gen, out("states.png"),
                [("Va", 1.0, "Va [m/s]"), ("alpha", DEG, "alpha [deg]"),
                 ("theta", DEG, "theta [deg]"), ("u", 1.0, "u [m/s]"), ("w", 1.0, "w [m/s]")],
                "Velocities and angles")
    if "lift" in ref:
        plot_series(ref, None, gen, out("forces.png"),
                    [("lift", 1.0, "lift [N]"), ("drag", 1.0, "drag [N]"),
                     ("omega_y", DEG, "omega_y [deg/s]")], "Aerodynamic forces and pitch rate")
    if runs:
        plot_corridors(ref, runs, track, gen, out("corridors.png"))
        plot_gusts(runs, out("gusts.png"))
        if "wind_us_est" in runs[0]:
            plot_wind_estimate(runs, out("wind_estimate.png"))
    if args.wind_sweep:
        plot_wind_family(args.wind_sweep, out("wind_family.png"))
    if args.wind_sweep_free:
        plot_wind_family(args.wind_sweep_free, out("wind_family_free_tf.png"))
        if args.wind_sweep:
            plot_wind_free_vs_fixed(args.wind_sweep, args.wind_sweep_free,
                                    out("wind_free_vs_fixed.png"))
    if args.start_sweep:
        plot_start_bundle(args.start_sweep, out("start_grid.png"))
    if args.turbulence:
        plot_turbulence(args.turbulence, out("turbulence.png"))
    if args.robustness:
        plot_robustness(args.robustness, out("robustness.png"))
    for p in written:
        print(p)


if __name__ == "__main__":
    main()
