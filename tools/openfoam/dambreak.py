#!/usr/bin/env python3
"""Peer check of capsim's `dam-break` case with OpenFOAM's interFoam.

Writes the same case as `flow::cases::dam_break` (water column a x 2a, a = 0.05715 m,
in a 4a x 4a box; no-slip floor, free-slip (slip) elsewhere; water 1000 kg/m^3,
1e-3 Pa s; air 1.2 kg/m^3, 1.8e-5 Pa s; no surface tension; g = 9.81), runs
blockMesh, setFields and interFoam, and prints the surge front Z = x/a against
T = t sqrt(2 g / a), measured exactly as capsim measures it: the last bottom-row cell
with alpha > 1e-3, filled from its left face by its fraction.

Usage: python3 tools/openfoam/dambreak.py N [WORKDIR]   (N cells per a; needs
`apt-get install openfoam`, v1912 tested). Not part of the test suite.
"""
import math
import os
import re
import shutil
import subprocess
import sys

A = 0.05715
BASHRC = os.environ.get("FOAM_BASHRC", "/usr/share/openfoam/etc/bashrc")
G = 9.81
HEADER = """FoamFile
{{
    version 2.0;
    format ascii;
    class {cls};
    object {obj};
}}
"""


def write(path, cls, obj, body):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(HEADER.format(cls=cls, obj=obj) + body)


def numerics(d, alpha):
    """fvSchemes and fvSolution shared by the interFoam cases (`alpha`: the solved
    phase fraction's field name)."""
    write(f"{d}/system/fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    div(rhoPhi,U) Gauss linearUpwind grad(U);
    div(phi,alpha) Gauss vanLeer;
    div(phirb,alpha) Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""")
    write(f"{d}/system/fvSolution", "dictionary", "fvSolution", f"""
solvers
{{
    "{alpha}.*" {{ nAlphaCorr 2; nAlphaSubCycles 1; cAlpha 1; MULESCorr yes;
        nLimiterIter 5; solver smoothSolver; smoother symGaussSeidel;
        tolerance 1e-8; relTol 0; }}
    "pcorr.*" {{ solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0; }}
    p_rgh {{ solver PCG; preconditioner DIC; tolerance 1e-9; relTol 0.01; }}
    p_rghFinal {{ $p_rgh; relTol 0; }}
    "(U|UFinal)" {{ solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0; }}
}}
PIMPLE {{ momentumPredictor yes; nOuterCorrectors 1; nCorrectors 3;
         nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }}
""")


def fields(d, alpha, alpha0, walls):
    """The initial fields U (at rest), `alpha` (uniform `alpha0`, setFields then paints
    the other phase) and p_rgh, with `walls` {patch: velocity condition} and an empty
    frontAndBack."""
    def patches(rule):
        return "\n".join(f"    {name} {{ {rule(kind)} }}" for name, kind in walls.items())
    for name, cls, dims, value, rule in (
        ("U", "volVectorField", "[0 1 -1 0 0 0 0]", "(0 0 0)", lambda k: f"type {k};"),
        (alpha, "volScalarField", "[0 0 0 0 0 0 0]", str(alpha0), lambda k: "type zeroGradient;"),
        ("p_rgh", "volScalarField", "[1 -1 -2 0 0 0 0]", "0",
         lambda k: "type fixedFluxPressure; value uniform 0;"),
    ):
        write(f"{d}/0/{name}", cls, name, f"""
dimensions {dims};
internalField uniform {value};
boundaryField
{{
{patches(rule)}
    frontAndBack {{ type empty; }}
}}
""")


def case(n, d):
    m = 4 * n
    L = 4 * A
    tscale = math.sqrt(2 * G / A)
    t_end = 2.6 / tscale
    write(f"{d}/system/blockMeshDict", "dictionary", "blockMeshDict", f"""
convertToMeters 1;
vertices ( (0 0 0) ({L} 0 0) ({L} {L} 0) (0 {L} 0)
           (0 0 {A / n}) ({L} 0 {A / n}) ({L} {L} {A / n}) (0 {L} {A / n}) );
blocks ( hex (0 1 2 3 4 5 6 7) ({m} {m} 1) simpleGrading (1 1 1) );
boundary
(
    floor {{ type wall; faces ((1 5 4 0)); }}
    sides {{ type wall; faces ((0 4 7 3) (2 6 5 1) (3 7 6 2)); }}
    frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}
);
""")
    write(f"{d}/system/controlDict", "dictionary", "controlDict", f"""
application interFoam;
startFrom startTime; startTime 0; stopAt endTime; endTime {t_end};
deltaT 1e-5; writeControl adjustableRunTime; writeInterval {t_end / 130};
purgeWrite 0; writeFormat ascii; writePrecision 8; writeCompression off;
timeFormat general; timePrecision 8; runTimeModifiable no;
adjustTimeStep yes; maxCo 0.2; maxAlphaCo 0.2; maxDeltaT 1;
""")
    numerics(d, "alpha.water")
    write(f"{d}/system/setFieldsDict", "dictionary", "setFieldsDict", f"""
defaultFieldValues ( volScalarFieldValue alpha.water 0 );
regions ( boxToCell {{ box (-1 -1 -1) ({A} {2 * A} 1);
          fieldValues ( volScalarFieldValue alpha.water 1 ); }} );
""")
    write(f"{d}/constant/transportProperties", "dictionary", "transportProperties", """
phases (water air);
water { transportModel Newtonian; nu 1e-06; rho 1000; }
air { transportModel Newtonian; nu 1.5e-05; rho 1.2; }
sigma 0;
""")
    write(f"{d}/constant/turbulenceProperties", "dictionary", "turbulenceProperties",
          "simulationType laminar;\n")
    write(f"{d}/constant/g", "uniformDimensionedVectorField", "g",
          "dimensions [0 1 -2 0 0 0 0];\nvalue (0 -9.81 0);\n")
    fields(d, "alpha.water", 0, {"floor": "noSlip", "sides": "slip"})
    return m, tscale


def read_alpha(path, count):
    with open(path) as f:
        text = f.read()
    body = text.split("internalField", 1)[1]
    if body.lstrip().startswith("uniform"):
        v = float(body.split()[1].rstrip(";"))
        return [v] * count
    start = body.index("(") + 1
    end = body.index(")", start)
    return [float(x) for x in body[start:end].split()]


def run_foam(d, pin=None):
    """blockMesh, setFields and interFoam on the case in `d` (interFoam pinned to CPU
    `pin` when given); returns interFoam's step count."""
    for cmd in ("blockMesh", "setFields", "interFoam"):
        pre = f"taskset -c {pin} " if pin is not None and cmd == "interFoam" else ""
        with open(f"{d}/log.{cmd}", "w") as log:
            # Debian's package needs its environment (etc/controlDict and friends).
            line = f". {BASHRC} >/dev/null 2>&1; {pre}{cmd} -case {d}"
            subprocess.run(["bash", "-c", line], stdout=log, stderr=subprocess.STDOUT,
                           check=True)
    with open(f"{d}/log.interFoam") as f:
        return sum(1 for line in f if line.startswith("Time = "))


def times(d):
    """The written time folders of a case, in order."""
    return sorted((x for x in os.listdir(d) if x.replace(".", "").replace("e-", "").isdigit()),
                  key=float)


def run(n, d, courant=0.2, pin=None, writes=True):
    """Writes and runs the case at Courant number `courant`; returns the front as
    [(T, Z)] and interFoam's step count. `writes` False: only the end is written (for
    timing: the 130 write times also cut some steps short to land on them)."""
    shutil.rmtree(d, ignore_errors=True)
    m, tscale = case(n, d)
    path = f"{d}/system/controlDict"
    with open(path) as f:
        text = f.read().replace("maxCo 0.2; maxAlphaCo 0.2;",
                                f"maxCo {courant}; maxAlphaCo {courant};")
    if not writes:
        text = re.sub(r"writeControl adjustableRunTime; writeInterval [^;]+;",
                      "writeControl runTime; writeInterval 1e9;", text)
    with open(path, "w") as f:
        f.write(text)
    steps = run_foam(d, pin)
    h = 4 * A / m
    rows = []
    for t in times(d):
        alpha = read_alpha(f"{d}/{t}/alpha.water", m * m)
        bottom = alpha[:m]
        last = max((i for i in range(m) if bottom[i] > 1e-3), default=0)
        z = (last + min(max(bottom[last], 0.0), 1.0)) * h / A
        rows.append((float(t) * tscale, z))
    return rows, steps


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    d = sys.argv[2] if len(sys.argv) > 2 else f"/tmp/capsim-of-dambreak-{n}"
    rows, _ = run(n, d)
    print("T,Z")
    for t, z in rows:
        print(f"{t:.4f},{z:.4f}")


if __name__ == "__main__":
    main()
