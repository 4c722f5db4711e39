#!/usr/bin/env python3
"""capsim against OpenFOAM's interFoam (v1912, the distribution package), side by side
on the same machine (issue 15): Hysing's rising bubble, test case 1, at h = 1/40 and
1/80, and the dam break at 32 cells per column. Both codes on one core
(`taskset -c CPU`, capsim with RAYON_NUM_THREADS=1), the runs interleaved (capsim,
interFoam, capsim, ...), CPU time per run (capsim: the process's user + system time;
interFoam: its own ExecutionTime, with its field writes and in a second run that writes
only the end), medians over
the repeats. Time steps, the same limits for both codes (the step counts are printed):
- the bubble: Courant 0.5 and the capillary limit x 1.0 (interFoam's maxDeltaT). capsim
  runs twice, with its explicit viscosity (whose stability limit is tighter than the
  capillary one at h = 1/80, so it takes more steps) and with its implicit viscosity
  (`IMPLICIT=1`: capillary-limited, as interFoam is, whose viscous term is implicit);
  each with Heun's two-stage step (the default) and with the one-stage step
  (`SCHEME=euler`, `flow::TimeScheme::Euler`: one projection per step; interFoam's
  PIMPLE here is one outer loop with three pressure correctors, `dambreak.numerics`);
- the dam break: Courant 0.2, capsim's limit there (`flow::cases::dam_break`, which also caps
  its step at h / (4 sqrt(2 g a))), Heun's and the one-stage step, for
  interFoam too (maxCo = maxAlphaCo = 0.2, `dambreak.py`'s default). interFoam's Courant
  number sums a cell's face fluxes, capsim's is the fastest face's, so at the same
  number interFoam's step is the shorter where the flow is oblique.

Errors: the bubble's c_min, v_max and y_c(3) against TP2D (Hysing et al. 2009, the
finest-grid values in ../shared/reference/hysing_case1.md); the dam break's front
against Martin & Moyce (max relative error, both codes measured the same way) and
between the two codes (the issue's criterion: both miss the experiment alike).

Usage: python3 tools/openfoam/side_by_side.py [REPEATS] [CPU]
(needs `cargo build --release -p flow --examples` and `apt-get install openfoam`).
Prints a Markdown table for docs/performance.md.
"""
import os
import re
import resource
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import dambreak  # noqa: E402
import hysing  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(HERE))
EXAMPLES = os.path.join(ROOT, "target", "release", "examples")
TP2D = {"c_min": 0.9013, "v_max": 0.2417, "y_c_end": 1.0813}
# capsim's Courant limit in the dam break (`flow::cases::dam_break`: cfl 0.2)
COURANT_DAM = 0.2


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_capsim(args, cpu, extra_env=None):
    env = dict(os.environ, RAYON_NUM_THREADS="1", **(extra_env or {}))
    t0 = child_cpu()
    out = subprocess.run(["taskset", "-c", str(cpu), os.path.join(EXAMPLES, args[0])] + args[1:],
                         env=env, capture_output=True, text=True, check=True).stdout
    return child_cpu() - t0, out


def foam_cpu(d):
    """interFoam's own CPU time (the last ExecutionTime of its log)."""
    with open(f"{d}/log.interFoam") as f:
        times = re.findall(r"ExecutionTime = ([0-9.eE+-]+) s", f.read())
    return float(times[-1])


def capsim_bubble(out):
    m = re.search(r"steps=(\d+) c_min=([0-9.]+) at [0-9.]+ v_max=([0-9.]+) at [0-9.]+ "
                  r"y_c\(end\)=([0-9.]+)", out)
    return {"steps": int(m.group(1)), "c_min": float(m.group(2)), "v_max": float(m.group(3)),
            "y_c_end": float(m.group(4))}


# capsim's variants: (name, environment of the example)
BUBBLE_VARIANTS = (
    ("explicit viscosity, Heun", {}),
    ("implicit viscosity, Heun", {"IMPLICIT": "1"}),
    ("explicit viscosity, one stage", {"SCHEME": "euler"}),
    ("implicit viscosity, one stage", {"IMPLICIT": "1", "SCHEME": "euler"}),
)
DAM_VARIANTS = (("Heun", {}), ("one stage", {"SCHEME": "euler"}))


def bubble(n, repeats, cpu):
    """Per capsim variant the median CPU and the last run's figures; interFoam's medians
    with writes and without, and its figures."""
    caps = {name: [] for name, _ in BUBBLE_VARIANTS}
    figs = {}
    foams, foams_nowrite = [], []
    foam_rows = foam_steps = None
    for _ in range(repeats):
        for name, env in BUBBLE_VARIANTS:
            t, out = run_capsim(["bubble", str(n)], cpu, env)
            caps[name].append(t)
            figs[name] = capsim_bubble(out)
        d = f"/tmp/capsim-sbs-hysing-{n}"
        hysing.WRITES = 120
        foam_rows, foam_steps = hysing.run(n, d, 1.0, pin=cpu)
        foams.append(foam_cpu(d))
        hysing.WRITES = 0
        hysing.run(n, d + "-nowrite", 1.0, pin=cpu)
        foams_nowrite.append(foam_cpu(d + "-nowrite"))
    fs = hysing.summary(foam_rows)
    fs["steps"] = foam_steps
    cap = {name: (statistics.median(caps[name]), figs[name]) for name, _ in BUBBLE_VARIANTS}
    return cap, statistics.median(foams), statistics.median(foams_nowrite), fs


def front_error(rows):
    """Max relative error of a front Z(T) against Martin & Moyce (T < 2.6)."""
    ref = []
    with open(os.path.join(ROOT, "..", "shared", "reference", "martin_moyce.csv")) as f:
        for line in f:
            if line[0].isdigit():
                t, z = map(float, line.split(","))
                ref.append((t, z))
    return max(abs(interp(rows, t) / z - 1.0) for t, z in ref if t <= rows[-1][0])


def interp(rows, t):
    for (t0, z0), (t1, z1) in zip(rows, rows[1:]):
        if t0 <= t <= t1:
            return z0 + (z1 - z0) * (t - t0) / (t1 - t0) if t1 > t0 else z1
    return rows[-1][1]


def dam(n, repeats, cpu):
    """Per capsim variant (median CPU, steps, front rows); interFoam's medians with
    writes and without, its steps and front rows."""
    caps = {name: [] for name, _ in DAM_VARIANTS}
    rows, steps = {}, {}
    foams, foams_nowrite = [], []
    foam_rows = None
    steps_f = steps_nw = 0
    for _ in range(repeats):
        for name, env in DAM_VARIANTS:
            t, out = run_capsim(["dambreak", str(n)], cpu, dict(env, FRONT_CSV="1"))
            caps[name].append(t)
            steps[name] = int(re.search(r"pressure solves: (\d+)", out).group(1))
            lines = out.split("T,Z\n", 1)[1].split()
            rows[name] = [tuple(map(float, x.split(","))) for x in lines]
        d = f"/tmp/capsim-sbs-dambreak-{n}"
        foam_rows, steps_f = dambreak.run(n, d, courant=COURANT_DAM, pin=cpu)
        foams.append(foam_cpu(d))
        _, steps_nw = dambreak.run(n, d + "-nowrite", courant=COURANT_DAM, pin=cpu,
                                   writes=False)
        foams_nowrite.append(foam_cpu(d + "-nowrite"))
    cap = {name: (statistics.median(caps[name]), steps[name], rows[name])
           for name, _ in DAM_VARIANTS}
    return (cap, statistics.median(foams), statistics.median(foams_nowrite), steps_f,
            steps_nw, foam_rows)


def pct(x, ref):
    return f"{100 * (x / ref - 1):+.2f} %"


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    cpu = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    print(f"| case | capsim CPU [s] (steps) | interFoam CPU [s] (steps), writes / none | "
          f"capsim / interFoam (no writes) | capsim errors | interFoam errors |")
    print("|---|---|---|---|---|---|")
    for n in (40, 80):
        cap, f, fn, fs = bubble(n, repeats, cpu)
        err = lambda s: ", ".join(f"{k} {pct(s[k], TP2D[k])}" for k in ("c_min", "v_max", "y_c_end"))
        for name, (cpu_s, figs) in cap.items():
            print(f"| Hysing 1, h = 1/{n}, capsim {name} | {cpu_s:.2f} ({figs['steps']}) | "
                  f"{f:.2f} / {fn:.2f} ({fs['steps']}) | {cpu_s / fn:.2f} | {err(figs)} | {err(fs)} |",
                  flush=True)
    cap, f, fn, sf, sn, foam_rows = dam(32, repeats, cpu)
    ef = front_error(foam_rows)
    for name, (c, sc, rows) in cap.items():
        between = max(abs(interp(rows, t) / z - 1.0) for t, z in foam_rows if t > 0)
        print(f"| dam break, 32 per column, Courant {COURANT_DAM}, capsim {name} | {c:.2f} ({sc}) | "
              f"{f:.2f} ({sf}) / {fn:.2f} ({sn}) | {c / fn:.2f} | front vs Martin & Moyce "
              f"{100 * front_error(rows):.1f} %; vs interFoam {100 * between:.1f} % | "
              f"front vs Martin & Moyce {100 * ef:.1f} % |", flush=True)

if __name__ == "__main__":
    main()
