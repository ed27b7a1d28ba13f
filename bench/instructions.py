"""Instruction counts of the bench sweeps (issue 12): what ``bench/runtime.py``
times, counted by valgrind's callgrind instead, so that two versions of the
code can be compared on a shared machine whose speed varies by 2x within
minutes (the counts are the same on every run).

For each sweep of ``bench/runtime.py`` a child process builds the case, warms
up, and counts with callgrind's instrumentation switched on only around
``K`` whole ``twbgen.flutter`` calls, around ``K`` loops of bare
``numpy.linalg.eig`` on the grid's matrices, around ``K`` loops of LAPACK's
``dgeev`` called directly on them (the sweep's own solver since the fifth
session of 2026-12-21, ``twbgen.flutter._geev``) and around nothing (the
switching itself); per sweep: the sweep's instructions, the bare solves',
their ratio, and the differences (the sweep's work besides the eigen-solves,
for the grid's solves; against ``dgeev`` the one comparable with the counts
of earlier versions, which called ``numpy.linalg.eig``).

An instruction ratio is not the time ratio: LAPACK's eigen-solver retires
several instructions per cycle, NumPy's small calls and the interpreter
fewer, so the time ratio is larger (Table 4-3: 1.2 in instructions, 1.55 in
time).  Use it to compare versions, not as the issue's measure.

Usage: ``python bench/instructions.py [t43] [mach] [nrel]`` (default t43,
nrel; the Mach sweep takes minutes under callgrind).  Needs ``valgrind`` and
``callgrind_control`` on the PATH; says so and exits 0 without them.
"""
from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
CASES = {
    "t43": ("table_4_3_cas_m75", "speed", (20.0, 150.0), 53),
    "mach": (None, "mach", (0.3, 0.85), 200),            # bench/run.py's Table 4-12 wing
    "nrel": ("nrel5mw_flutter", "omega", (1.5, 3.5), 41),
}
REPEAT = 3

CHILD = r"""
import os, subprocess, sys
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"
import importlib, numpy as np, twbgen
from twbgen.case import example_path
fl = importlib.import_module("twbgen.flutter")
example, vary, lo, hi, points, what, repeat = sys.argv[1:8]
lo, hi, points, repeat = float(lo), float(hi), int(points), int(repeat)
if example == "-":
    sys.path.insert(0, sys.argv[8])
    from run import table_4_12_wing
    case = table_4_12_wing()
else:
    case = twbgen.load_case(example_path(example))
grid = fl._Sweep(case, vary, "modal", None).matrices(np.linspace(lo, hi, points))
from scipy.linalg.lapack import dgeev
lwork = fl._geev_work(grid.shape[1], True)
work = {"sweep": lambda: fl.flutter(case, vary, (lo, hi), points),
        "bare": lambda: [np.linalg.eig(a) for a in grid],
        "geev": lambda: [dgeev(a, compute_vl=0, lwork=lwork) for a in grid],
        "none": lambda: None}[what]
for _ in range(2):
    work()
subprocess.run(["callgrind_control", "-i", "on", str(os.getpid())], stdout=subprocess.DEVNULL)
for _ in range(repeat):
    work()
subprocess.run(["callgrind_control", "-i", "off", str(os.getpid())], stdout=subprocess.DEVNULL)
"""


def count(example, vary, rng, points, what, repeat=REPEAT):
    """Instructions callgrind collected in a child process (``what``:
    ``sweep``, ``bare`` or ``none``, ``repeat`` times)."""
    cmd = ["valgrind", "--tool=callgrind", "--instr-atstart=no", "--callgrind-out-file=/dev/null",
           sys.executable, "-c", CHILD, example or "-", vary, str(rng[0]), str(rng[1]), str(points), what,
           str(repeat), str(HERE)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stderr
    for line in out.splitlines():
        if "Collected" in line:
            return int(line.split()[-1])
    raise RuntimeError(f"callgrind reported no count:\n{out[-2000:]}")


def bench(key):
    example, vary, rng, points = CASES[key]
    none = count(example, vary, rng, points, "none")
    sweep = (count(example, vary, rng, points, "sweep") - none) / REPEAT
    bare = (count(example, vary, rng, points, "bare") - none) / REPEAT
    geev = (count(example, vary, rng, points, "geev") - none) / REPEAT
    return {"case": key, "points": points, "sweep_instructions": sweep, "bare_instructions": bare,
            "ratio": sweep / bare, "besides_eigen_solves": sweep - bare,
            "geev_instructions": geev, "besides_geev": sweep - geev}


def main(argv=None):
    keys = (argv if argv is not None else sys.argv[1:]) or ["t43", "nrel"]
    if not (shutil.which("valgrind") and shutil.which("callgrind_control")):
        print("bench/instructions.py: valgrind (callgrind) is not installed; nothing counted")
        return 0
    results = []
    for key in keys:
        r = bench(key)
        results.append(r)
        print(f"{key} ({r['points']} points): sweep {r['sweep_instructions'] / 1e6:.2f} M instructions, "
              f"bare eigen-solves {r['bare_instructions'] / 1e6:.2f} M, ratio {r['ratio']:.3f}, "
              f"besides the eigen-solves {r['besides_eigen_solves'] / 1e6:.2f} M; LAPACK's dgeev called "
              f"directly (the sweep's solver) {r['geev_instructions'] / 1e6:.2f} M, the sweep besides it "
              f"{r['besides_geev'] / 1e6:.2f} M", flush=True)
    if os.environ.get("TWBGEN_BENCH_JSON"):
        pathlib.Path(os.environ["TWBGEN_BENCH_JSON"]).write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
