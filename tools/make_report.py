#!/usr/bin/env python3
"""out/report.md from the JSON/CSV files of a demo run (nothing recomputed).

  make_report.py --generate DIR --track DIR --start_sweep DIR --wind_sweep DIR
                 --figures DIR --out out/report.md
"""
import argparse
import csv
import json
import os


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    for name in ("generate", "track", "start_sweep", "wind_sweep", "turbulence", "robustness",
                 "figures", "out"):
        ap.add_argument("--" + name, required=name in ("generate", "out"))
    a = ap.parse_args()
    base = os.path.dirname(os.path.abspath(a.out))
    rel = lambda p: os.path.relpath(p, base)
    g = load(os.path.join(a.generate, "summary.json"))
    L = ["# perchland demo report", ""]
    L += ["## Generation (nominal scenario)", "",
          "| quantity | perchland | paper / reference |", "|---|---|---|",
          "| status | %s | |" % g["status"],
          "| objective J | %.2f | prototype optimum 992.07; IPOPT 992.95 |" % g["objective"],
          "| max defect (re-integrated) | %.1e | IPOPT 7e-8 |" % g["max_defect"],
          "| max violation (re-integrated) | %.1e | |" % g["max_violation"],
          "| solve time | %.3f s | IPOPT 2.5 s on this machine |" % g["solve_seconds"],
          "| iterations (Gauss-Newton + exact) | %d + %d | IPOPT 196 |" % (
              g["iterations"]["gauss_newton"], g["iterations"]["exact_hessian"]),
          "| stall entry | %.2f s | ~0.8 s |" % g["phases"]["stall_entry_s"],
          "| stable deep stall | %.1f-%.1f s at %.2f deg | ~6.5-18.8 s at 49.1 deg |" % (
              g["phases"]["deep_stall_start_s"], g["phases"]["deep_stall_end_s"],
              g["phases"]["deep_stall_alpha_deg"]),
          "| stall exit | %.2f s | ~21.7 s |" % g["phases"]["stall_exit_s"], ""]
    if a.track:
        t = load(os.path.join(a.track, "summary.json"))
        f = t["final"]
        L += ["## Tracking: %d gusty Monte Carlo runs" % t["runs"], "",
              "| quantity | perchland | paper |", "|---|---|---|",
              "| tracked | %d | 92 |" % t["tracked"],
              "| met the requirements | %d | 90 |" % t["met_requirements"],
              "| x(t_f) | %.3f +- %.3f m | 0.040 +- 0.048 m |" % (f["x"]["mean"], f["x"]["std"]),
              "| z(t_f) | %.3f +- %.3f m | -4.229 +- 0.025 m |" % (f["z"]["mean"], f["z"]["std"]),
              "| Va(t_f) | %.3f +- %.3f m/s | 7.096 +- 0.097 m/s |" % (f["Va"]["mean"], f["Va"]["std"]),
              "| NMPC step median / p95 / p99 / max | %.2f / %.2f / %.2f / %.1f ms | not reported |" % (
                  t["solve_ms"]["median"], t["solve_ms"]["p95"], t["solve_ms"].get("p99", float("nan")),
                  t["solve_ms"]["max"]),
              "| NMPC steps not converged (KKT) | %s of %s | |" % (
                  t.get("not_converged_steps", "?"), t.get("steps", "?")),
              "| study wall time | %.1f s | |" % t["seconds"], ""]
    for name, label, paper in (("start_sweep", "Start-position grid", "117 of 121 feasible"),
                               ("wind_sweep", "Constant-wind sweep", "feasible for -6 ... 0 m/s")):
        d = getattr(a, name)
        if not d:
            continue
        s = load(os.path.join(d, "summary.json"))
        with open(os.path.join(d, "study.csv"), newline="") as fh:
            rows = list(csv.DictReader(fh))
        L += ["## %s" % label, "",
              "%d of %d cases feasible (paper: %s); %.1f s of solving in all." % (
                  s["feasible"], s["cases"], paper, s["solve_seconds_total"]), ""]
        if name == "wind_sweep":
            L += ["| u_s [m/s] | t_f [s] | status | J | deep-stall AoA [deg] | solve [s] | found by |",
                  "|---|---|---|---|---|---|---|"]
            for r in rows:
                L.append("| %s | %s | %s | %.1f | %.2f | %.1f | %s |" % (
                    r["wind_us"], r["tf"], r["status"], float(r["objective"]),
                    float(r["deep_stall_alpha_deg"]), float(r["solve_seconds"]),
                    r.get("found_by", "")))
            L.append("")
        elif s["infeasible"]:
            L += ["Infeasible: " + ", ".join(c["label"] for c in s["infeasible"]), ""]
    if a.turbulence:
        tb = load(os.path.join(a.turbulence, "summary.json"))
        L += ["## Tracking margin against gust intensity", "",
              "%d gusty runs per level (seeds %d ...), %s intervals; the paper's level is std 0.5, "
              "clip 0.2 m/s." % (tb["runs_per_level"], tb["seed"], tb["interval"]), "",
              "| noise std | clip [m/s] | met | 95 % interval | x(t_f) [m] | z(t_f) [m] | Va(t_f) [m/s] |",
              "|---|---|---|---|---|---|---|"]
        for l in tb["levels"]:
            L.append("| %.2f | %s | %d / %d | %.1f-%.1f %% | %.3f +- %.3f | %.3f +- %.3f | %.3f +- %.3f |" % (
                l["std"], "lifted" if l["clip"] is None else "%.2f" % l["clip"], l["met"], l["runs"],
                100 * l["met_ci95"][0], 100 * l["met_ci95"][1], l["x"]["mean"], l["x"]["std"],
                l["z"]["mean"], l["z"]["std"], l["Va"]["mean"], l["Va"]["std"]))
        L.append("")
    if a.robustness:
        rb = load(os.path.join(a.robustness, "summary.json"))
        L += ["## Robustness: the closed loop on its sensors", "",
              "%d runs per point (seeds %d ...), %s intervals; the estimator, the documented sensor "
              "noise and the abort at every point (docs/method.md, \"Robustness study\")."
              % (rb["runs_per_level"], rb["seed"], rb["interval"]), "",
              "| factor | value | re-planning | landed | aborted | missed | landed 95 % | "
              "re-plans (handed over) | re-plan median [ms] | step median / p99.9 [ms] |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for p in rb["points"]:
            L.append("| %s | %g | %s | %d | %d | %d | %.0f-%.0f %% | %d (%d) | %.0f | %.2f / %.2f |" % (
                p["factor"], p["value"], "on" if p["replanning"] else "off", p["landed"],
                p["aborted"], p["missed"], 100 * p["landed_ci95"][0], 100 * p["landed_ci95"][1],
                p["replans"]["count"], p["replans"]["handed_over"], p["replans"]["median_ms"],
                p["step_ms"]["median"], p["step_ms"]["p99.9"]))
        L.append("")
    if a.figures:
        L += ["## Figures", ""]
        for fig in ("trajectory", "inputs", "states", "forces", "corridors", "gusts",
                    "start_grid", "wind_family", "turbulence", "robustness", "wind_estimate"):
            p = os.path.join(a.figures, fig + ".png")
            if os.path.exists(p):
                L += ["![%s](%s)" % (fig, rel(p)), ""]
    with open(a.out, "w") as fh:
        fh.write("\n".join(L) + "\n")
    print(a.out)


if __name__ == "__main__":
    main()
