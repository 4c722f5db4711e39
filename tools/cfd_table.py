#!/usr/bin/env python3
"""Tables of the coupled-CFD study written by tools/cfd_study.sh: displacement after
1 s, mean and max speed, largest surface pressure, energy residual and wall/CPU time
per run, and the observed order of the three-resolution study. Also runs the reduced
model on the same cases for the side-by-side (target/release/capsim)."""
import json, os, re, subprocess, sys

out = sys.argv[1]
binary = os.environ.get("CAPSIM", "target/release/capsim")

def summary(name):
    p = os.path.join(out, name + ".json")
    if not os.path.exists(p):
        return None
    return json.load(open(p))["summary"]

def times(name):
    p = os.path.join(out, name + ".time")
    if not os.path.exists(p):
        return None, None
    t = open(p).read()
    wall = re.search(r"Elapsed \(wall clock\) time.*: (.*)", t)
    user = re.search(r"User time \(seconds\): (.*)", t)
    def secs(s):
        parts = [float(x) for x in s.split(":")]
        v = 0.0
        for x in parts:
            v = 60 * v + x
        return v
    return (secs(wall.group(1)) if wall else None, float(user.group(1)) if user else None)

def row(name, label):
    s = summary(name)
    w, u = times(name)
    if s is None:
        return f"| {label} | not run | | | | | |"
    e = s["energy"]
    return (f"| {label} | {1e3 * s['displacement']:.3f} | {1e3 * s['mean_speed']:.2f} | "
            f"{1e3 * s['max_speed']:.2f} | {s['surface_pressure_max']:.1f} | "
            f"{e['residual'] / e['input']:.1e} | {w:.0f} s / {u:.0f} s |")

head = ("| run | displacement at 1 s [mm] | mean speed [mm/s] | max speed [mm/s] | "
        "max surface pressure [Pa] | energy residual / input | wall / CPU time |\n"
        "|---|---|---|---|---|---|---|")
print("Baseline (30 Hz, duty 0.8, 10.38 mN, coverage 50 %, 0.3 Pa s), clearance 2 mm, film 0.05 mm:\n")
print(head)
for n, l in [("h2.0", "2 mm cells, 80 mm"), ("h2.0L", "2 mm cells, 160 mm"),
             ("h1.5", "1.5 mm cells, 81 mm"), ("h1.0", "1 mm cells, 80 mm"),
             ("h2.0f2e-4", "2 mm, film 0.2 mm"), ("h2.0f2e-3", "2 mm, no sub-grid film (film = clearance)")]:
    print(row(n, l))
d = [summary(n) for n in ("h2.0", "h1.5", "h1.0")]
if all(d):
    import math
    x = [s["displacement"] for s in d]
    # cell ratios 2 : 1.5 : 1 are not constant: solve for the order p of
    # x_h = x_0 + C h^p through the three points
    h = [2.0, 1.5, 1.0]
    def f(p):
        return (x[0] - x[1]) / (x[1] - x[2]) - (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p)
    lo, hi = 0.05, 8.0
    if f(lo) * f(hi) < 0:
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if f(lo) * f(mid) <= 0:
                hi = mid
            else:
                lo = mid
        p = 0.5 * (lo + hi)
        c = (x[1] - x[2]) / (h[1] ** p - h[2] ** p)
        print(f"\nobserved order of the displacement at 1 s: {p:.2f}; extrapolated {1e3 * (x[2] - c * h[2] ** p):.3f} mm")
    else:
        print("\nno monotone convergence of the displacement over 2 / 1.5 / 1 mm: "
              + ", ".join(f"{1e3 * v:.3f}" for v in x) + " mm")

print("\nScenario cases on the CFD (2 mm cells, 2 mm clearance) against the reduced model:\n")
print("| case | CFD displacement [mm] | reduced model [mm] | CFD max surface pressure [Pa] | reduced [Pa] | CPU time |\n|---|---|---|---|---|---|")
cases = [("s1_c0.2_v0.3", "coverage 20 %, 0.3 Pa s", ["--set", "fluid.coverage=0.2"]),
         ("h2.0", "coverage 50 %, 0.3 Pa s", []),
         ("s1_c0.8_v0.3", "coverage 80 %, 0.3 Pa s", ["--set", "fluid.coverage=0.8"]),
         ("s1_c0.5_v0.1", "coverage 50 %, 0.1 Pa s", ["--set", "fluid.viscosity=0.1", "--set", "fluid.density=1010.0"]),
         ("s1_c0.5_v0.5", "coverage 50 %, 0.5 Pa s", ["--set", "fluid.viscosity=0.5", "--set", "fluid.density=1090.0"])]
for la in ["0.0025", "0.004", "0.0055", "0.007", "0.0085"]:
    cases.append((f"s3_la{la}", f"L_a = {1e3 * float(la):.1f} mm, 0.2 Pa s",
                  ["--set", "fluid.viscosity=0.2", "--set", "fluid.density=1040.0", "--set", f"capsule.end_semi_axis={la}"]))
for name, label, sets in cases:
    s = summary(name)
    r = subprocess.run([binary, "run", "--out", os.path.join(out, "reduced"), "--name", name,
                        "--set", "output.png=false", "--set", "output.csv=false"] + sets,
                       capture_output=True, text=True)
    rs = json.load(open(os.path.join(out, "reduced", name + ".json")))["summary"] if r.returncode == 0 else None
    w, u = times(name)
    cfd = f"{1e3 * s['displacement']:.3f}" if s else "not run"
    cfdp = f"{s['surface_pressure_max']:.1f}" if s else ""
    red = f"{1e3 * rs['displacement']:.3f}" if rs else "failed"
    redp = f"{rs['surface_pressure_max']:.1f}" if rs and rs['surface_pressure_max'] is not None else ""
    print(f"| {label} | {cfd} | {red} | {cfdp} | {redp} | {u:.0f} s |" if u else f"| {label} | {cfd} | {red} | {cfdp} | {redp} | |")
