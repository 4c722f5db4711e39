#!/usr/bin/env python3
"""The paper's 45 scenario cases on the coupled CFD against the reduced model, as the
markdown tables of docs/validation.md (`cfd-scenarios`).

usage: tools/cfd_scenarios.py CFD_ROOT REDUCED_ROOT

CFD_ROOT holds `scenario1/`, `scenario2/`, `scenario3/` from
  capsim sweep scenarioN --set fluid.model=cfd [--set ...] --jobs 1 --out CFD_ROOT
and REDUCED_ROOT the same sweeps with the reduced model (`capsim sweep scenarioN --out
REDUCED_ROOT`). Each case's JSON (`cases/*.json`) gives its axes and results; the wall
time of a CFD case is the time between its JSON and the one written before it (the
sweep runs one case at a time with --jobs 1; the first case's start is the folder's
creation, read from the `cases/` folder's oldest entry less its own run, so the first
row's time is left blank). A case JSON with `wall_seconds` (sweeps since session 24) gives
the case's own elapsed time instead, which is what the column then shows, with --jobs N
as well (N cases sharing the cores: each ran beside N - 1 others). Without it, with env
JOBS=N > 1 the interval says nothing about a case, and the column is left out.
"""
import json
import os
import sys

AXES = {
    "scenario1": [("fluid", "coverage"), ("fluid", "viscosity")],
    "scenario2": [("drive", "frequency"), ("drive", "duty")],
    "scenario3": [("capsule", "end_semi_axis")],
}
LABEL = {
    "coverage": lambda v: f"coverage {100 * v:.0f} %",
    "viscosity": lambda v: f"{v:g} Pa s",
    "frequency": lambda v: f"{v:g} Hz",
    "duty": lambda v: f"duty {v:g}",
    "end_semi_axis": lambda v: f"L_a = {1e3 * v:g} mm",
}


def cases(root, scen):
    d = os.path.join(root, scen, "cases")
    out = []
    for name in os.listdir(d):
        if not name.endswith(".json"):
            continue
        path = os.path.join(d, name)
        j = json.load(open(path))
        key = tuple(j["case"][s][k] for s, k in AXES[scen])
        out.append((os.path.getmtime(path), key, j["summary"], j.get("wall_seconds")))
    out.sort()
    rows = {}
    prev = None
    for t, key, s, own in out:
        rows[key] = (s, own if own is not None else (None if prev is None else t - prev), own is not None)
        prev = t
    return rows


def main():
    cfd_root, red_root = sys.argv[1], sys.argv[2]
    jobs = int(os.environ.get("JOBS", "1"))
    for scen in ["scenario1", "scenario2", "scenario3"]:
        try:
            cfd = cases(cfd_root, scen)
        except FileNotFoundError:
            print(f"{scen}: no CFD sweep\n")
            continue
        timed = jobs == 1 or all(own for _, _, own in cfd.values())
        red = cases(red_root, scen)
        names = [k for _, k in AXES[scen]]
        print(f"{scen} ({len(cfd)} cases on the CFD):\n")
        print("| case | CFD displacement at 1 s [mm] | reduced [mm] | CFD max surface pressure [Pa] | reduced [Pa] | CFD regime |"
              + (" wall time |" if timed else ""))
        print("|---|---|---|---|---|---|" + ("---|" if timed else ""))
        for key in sorted(red):
            label = ", ".join(LABEL[n](v) for n, v in zip(names, key))
            r = red[key][0]
            if key in cfd:
                c, wall, _ = cfd[key]
                regime = c["regime"].split(":")[0]
                time = (" " + ("" if wall is None else f"{wall:.0f} s") + " |") if timed else ""
                print(f"| {label} | {1e3 * c['displacement']:.3f} | {1e3 * r['displacement']:.3f} | "
                      f"{c['surface_pressure_max']:.1f} | {r['surface_pressure_max']:.1f} | {regime} |{time}")
            else:
                print(f"| {label} | not run | {1e3 * r['displacement']:.3f} | | {r['surface_pressure_max']:.1f} | |"
                      + (" |" if timed else ""))
        print()


main()
