#!/usr/bin/env python3
"""Hysing et al. (2009) rising bubble, test case 1, with OpenFOAM's interFoam: the
same set-up as `flow::cases::rising_bubble` (box [0,1] x [0,2], bubble radius 0.25 at
(0.5, 0.5); rho 1000 / 100, mu 10 / 1, sigma 24.5, g 0.98; no slip on the top and
bottom, free slip on the sides; to t = 3), and the benchmark quantities measured from
the written fields: circularity (marching squares on the alpha = 0.5 contour of the
cell-centre field), centre of mass and rise velocity (the bubble's alpha-weighted
means).

Time step: interFoam's own Courant limits (maxCo = maxAlphaCo = 0.5, capsim's cfl)
and maxDeltaT = the capillary limit sqrt((rho1 + rho2) h^3 / (4 pi sigma)), capsim's
`flow::interface::tension::capillary_dt`, x `CAP` (1.0 by default).

Usage: python3 tools/openfoam/hysing.py N [WORKDIR]   (N cells per unit; needs
`apt-get install openfoam`, v1912 tested). Prints one line of results.
"""
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dambreak import fields, numerics, read_alpha, run_foam, times, write  # noqa: E402

RHO1, MU1, RHO2, MU2, SIGMA, G = 1000.0, 10.0, 100.0, 1.0, 24.5, 0.98
T_END = 3.0
# Fields are written every k steps (about WRITES times over the run): a write time
# on a fixed clock would cut the capillary-limited step (writeControl
# adjustableRunTime lands on every write time), and writing every step would cost
# more than the solve. WRITES = 0: only the end is written (for timing).
WRITES = int(os.environ.get("WRITES", "120"))


def capillary_dt(h):
    return math.sqrt((RHO1 + RHO2) * h ** 3 / (4 * math.pi * SIGMA))


def case(n, d, cap=1.0):
    nx, ny = n, 2 * n
    h = 1.0 / n
    write(f"{d}/system/blockMeshDict", "dictionary", "blockMeshDict", f"""
convertToMeters 1;
vertices ( (0 0 0) (1 0 0) (1 2 0) (0 2 0) (0 0 {h}) (1 0 {h}) (1 2 {h}) (0 2 {h}) );
blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} 1) simpleGrading (1 1 1) );
boundary
(
    bottom {{ type wall; faces ((1 5 4 0)); }}
    top {{ type wall; faces ((3 7 6 2)); }}
    sides {{ type wall; faces ((0 4 7 3) (2 6 5 1)); }}
    frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}
);
""")
    write(f"{d}/system/controlDict", "dictionary", "controlDict", f"""
application interFoam;
startFrom startTime; startTime 0; stopAt endTime; endTime {T_END};
deltaT {cap * capillary_dt(h)}; writeControl {"timeStep" if WRITES else "runTime"};
writeInterval {max(1, round(T_END / (cap * capillary_dt(h)) / WRITES)) if WRITES else T_END};
purgeWrite 0; writeFormat ascii; writePrecision 8; writeCompression off;
timeFormat general; timePrecision 8; runTimeModifiable no;
adjustTimeStep yes; maxCo 0.5; maxAlphaCo 0.5; maxDeltaT {cap * capillary_dt(h)};
""")
    numerics(d, "alpha.liquid")
    write(f"{d}/system/setFieldsDict", "dictionary", "setFieldsDict", """
defaultFieldValues ( volScalarFieldValue alpha.liquid 1 );
regions ( cylinderToCell { p1 (0.5 0.5 -1); p2 (0.5 0.5 1); radius 0.25;
          fieldValues ( volScalarFieldValue alpha.liquid 0 ); } );
""")
    write(f"{d}/constant/transportProperties", "dictionary", "transportProperties", f"""
phases (liquid gas);
liquid {{ transportModel Newtonian; nu {MU1 / RHO1}; rho {RHO1}; }}
gas {{ transportModel Newtonian; nu {MU2 / RHO2}; rho {RHO2}; }}
sigma {SIGMA};
""")
    write(f"{d}/constant/turbulenceProperties", "dictionary", "turbulenceProperties",
          "simulationType laminar;\n")
    write(f"{d}/constant/g", "uniformDimensionedVectorField", "g",
          f"dimensions [0 1 -2 0 0 0 0];\nvalue (0 {-G} 0);\n")
    fields(d, "alpha.liquid", 1, {"bottom": "noSlip", "top": "noSlip", "sides": "slip"})
    return nx, ny, h


def read_uy(path, count):
    with open(path) as f:
        text = f.read()
    body = text.split("internalField", 1)[1]
    if body.lstrip().startswith("uniform"):
        return [0.0] * count
    start = body.index("(") + 1
    out = []
    for tok in body[start:].split(")")[:count]:
        parts = tok.replace("(", " ").split()
        out.append(float(parts[1]))
    return out


def perimeter(gas, nx, ny, h):
    """Length of the gas = 0.5 contour of the cell-centre field (marching squares,
    linear interpolation on the edges of the dual cells)."""
    total = 0.0
    for j in range(ny - 1):
        for i in range(nx - 1):
            v = [gas[j * nx + i], gas[j * nx + i + 1], gas[(j + 1) * nx + i + 1],
                 gas[(j + 1) * nx + i]]
            corners = [(0, 0), (1, 0), (1, 1), (0, 1)]
            pts = []
            for k in range(4):
                a, b = v[k] - 0.5, v[(k + 1) % 4] - 0.5
                if (a < 0) != (b < 0):
                    s = a / (a - b)
                    (x0, y0), (x1, y1) = corners[k], corners[(k + 1) % 4]
                    pts.append((x0 + s * (x1 - x0), y0 + s * (y1 - y0)))
            if len(pts) == 2:
                total += math.dist(pts[0], pts[1])
            elif len(pts) == 4:  # saddle: pair the crossings in order
                total += math.dist(pts[0], pts[1]) + math.dist(pts[2], pts[3])
    return total * h


def measure(d, nx, ny, h):
    """(t, circularity, y_c, v_c) at every written time."""
    rows = []
    for t in times(d):
        alpha = read_alpha(f"{d}/{t}/alpha.liquid", nx * ny)
        gas = [1.0 - a for a in alpha]
        area = sum(gas) * h * h
        yc = sum(g * ((k // nx) + 0.5) * h for k, g in enumerate(gas)) * h * h / area
        uy = read_uy(f"{d}/{t}/U", nx * ny) if float(t) > 0 else [0.0] * (nx * ny)
        vc = sum(g * u for g, u in zip(gas, uy)) * h * h / area
        circ = 2.0 * math.sqrt(math.pi * area) / perimeter(gas, nx, ny, h)
        rows.append((float(t), circ, yc, vc))
    return rows


def run(n, d, cap=1.0, pin=None):
    """Writes and runs the case; returns (rows, steps). `pin`: a CPU for taskset."""
    shutil.rmtree(d, ignore_errors=True)
    nx, ny, h = case(n, d, cap)
    steps = run_foam(d, pin)
    return measure(d, nx, ny, h), steps


def summary(rows):
    c_min = min(rows, key=lambda r: r[1])
    v_max = max(rows, key=lambda r: r[3])
    return {"c_min": c_min[1], "t_c_min": c_min[0], "v_max": v_max[3],
            "t_v_max": v_max[0], "y_c_end": rows[-1][2]}


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    d = sys.argv[2] if len(sys.argv) > 2 else f"/tmp/capsim-of-hysing-{n}"
    cap = float(os.environ.get("CAP", "1.0"))
    rows, steps = run(n, d, cap)
    s = summary(rows)
    print(f"n={n} steps={steps} c_min={s['c_min']:.4f} at {s['t_c_min']:.2f} "
          f"v_max={s['v_max']:.4f} at {s['t_v_max']:.2f} y_c(3)={s['y_c_end']:.4f}")


if __name__ == "__main__":
    main()
