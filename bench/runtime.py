"""Runtime benchmark (``make bench``), issue 12: ratios in the same process,
one BLAS thread, best of 9 for the sweeps (sweep and bare solves
interleaved), 3 elsewhere; never asserted wall-clock times.

* flutter sweeps (``twbgen.flutter``, the whole call: model preparation,
  grid, tracking and refinement) against the bare eigen-solves
  (``numpy.linalg.eig``, one call per matrix) of the same state matrices
  (and, besides, against LAPACK's ``dgeev`` called per matrix through SciPy,
  the routine the sweep calls, without numpy's handling around each call):
  the grid's (``grid``, the issue's definition) and every matrix the sweep
  solves, refinement steps included (``all``); every solve of the sweep goes
  through ``_Sweep.solve`` (stacked) or, eigenvalues only (the refinement's
  accepted point), ``_Sweep.spectrum``, where they are recorded (and timed
  as ``eig`` and ``eigvals``); for a
  rotating blade also with its modal basis's eigen-solves (the structure's
  symmetric eigen-solve at every point, timed as ``numpy.linalg.eigh``,
  LAPACK's; the model itself solves small blocks with the faster compiled
  ``twbgen.small_eigh``) counted as bare solves.  Where the
  grid is small, also at 4x the points: the sweep's fixed cost and its cost
  per point against the eigen-solve's.  Cases: Table 4-3 wing speed sweep (Wagner, 53 points),
  Table 4-12 wing Mach sweep (indicial, 200 points), NREL 5-MW rotor-speed
  sweep (``nrel5mw_flutter``, Wagner, 41 points);
* bifurcations (``twbgen.bifurcation``, the whole call: checks, the
  prepared nonlinear model built afresh, every step's reduced model and
  classification) against the time integrations inside it
  (``twbgen.nonlinear.simulate``, timed in the same run): the Table 4-3
  wing over speed (6 steps, 60 s each) and the NREL 5-MW blade over rotor
  speed (7 steps, 100 s each);
* cold start: the ``make demo`` command in a fresh process on an empty Numba
  cache against the same command with the cache filled (CPU time of the
  child process, best of 3); the same for the NREL 5-MW rotor-speed
  command, whose first run compiles ``twbgen.small_eigh``.

Usage: ``python bench/runtime.py [--no-cold] [--json]``.
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")     # one BLAS thread, before numpy loads

import argparse
import json
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
DEMO = ["flutter", "table_4_3_cas_m75", "--vary", "speed", "--range", "20", "150", "--points", "53"]
# a rotating blade's first command compiles what only rotating blades use
# (twbgen.small_eigh), once per Numba cache
ROTATING = ["flutter", "nrel5mw_flutter", "--vary", "omega", "--range", "1.5", "3.5", "--points", "41"]


def best_of(fn, repeat=3, clock=time.process_time):
    """Best of ``repeat`` runs.  In-process timings use the process's CPU
    time: with one BLAS thread it is the work done, and unlike wall-clock
    time it does not count the other processes of a shared machine."""
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return min(times)


def sweeps():
    import twbgen
    import importlib
    fl = importlib.import_module("twbgen.flutter")   # the module (twbgen.flutter is also the function)
    from twbgen.case import example_path
    sys.path.insert(0, str(HERE))
    from run import table_4_12_wing
    return [
        ("Table 4-3 speed sweep", twbgen.load_case(example_path("table_4_3_cas_m75")), "speed", (20.0, 150.0), 53),
        ("Table 4-12 Mach sweep", table_4_12_wing(), "mach", (0.3, 0.85), 200),
        ("NREL 5-MW rotor-speed sweep", twbgen.load_case(example_path("nrel5mw_flutter")), "omega", (1.5, 3.5), 41),
    ], fl


def _grid_matrices(fl, case, vary, rng, points, spectra=None):
    """The state matrices the sweep solves (recorded at ``_Sweep.solve``):
    ``(all of them, the grid's)``, and the sweep's result; ``spectra``, a
    list, receives those whose eigenvalues alone it solves
    (``_Sweep.spectrum``: the refinement's accepted point)."""
    solved = []
    original, spectrum = fl._Sweep.solve, fl._Sweep.spectrum

    def recording(self, A, values):       # every eigen-solve of the sweep goes through _Sweep.solve
        solved.extend(np.array(a) for a in A)
        return original(self, A, values)

    def recording_spectrum(self, A, value):
        if spectra is not None:
            spectra.append(np.array(A))
        return spectrum(self, A, value)
    fl._Sweep.solve, fl._Sweep.spectrum = recording, recording_spectrum
    try:
        result = fl.flutter(case, vary, rng, points)
    finally:
        fl._Sweep.solve, fl._Sweep.spectrum = original, spectrum
    return solved, solved[:points], result


def _modal_matrices(fl, case, vary, rng, points):
    """The standard-form structural matrices ``C(Omega) = L^-1 K(Omega) L^-T``
    whose stacked ``eigh`` gives a rotating blade's modal basis at each grid
    point on the modal route (a second eigen-solve per point, besides the
    state matrix's), as the model solves them: a list of stacks, the whole
    ``C`` or the blocks of its uncoupled field groups (``_FieldBlocks``);
    ``None`` where the basis is fixed."""
    model = fl._Sweep(case, vary, "modal", None).model
    if model.fixed is not None or model.strips is None:
        return None
    values = np.linspace(*rng, points)
    model.state_matrices(values)                    # sets up the standard form
    return model._standard.matrices([model.point(v)["omega"] for v in values])


def bench_sweep(name, case, vary, rng, points, fl, repeat=9, scale=4):
    """The sweep against the bare eigen-solves of its matrices, best of
    ``repeat`` interleaved, and the median of the rounds' own ratios (each
    sweep against the bare solves run right after it: robust to the slow
    phases of a shared machine, which a best-of pairs across rounds); and,
    where the grid is small, the same at
    ``scale`` times the points, which splits the sweep's cost into a fixed
    part and a part per point (to compare with the eigen-solve's)."""
    fl.flutter(case, vary, rng, points)                  # compile / warm up
    spectra = []
    solved, grid, result = _grid_matrices(fl, case, vary, rng, points, spectra)
    # interleaved, so that the sweep and its bare solves see the same load
    # of a shared machine
    rounds = []
    modal = _modal_matrices(fl, case, vary, rng, points)
    from scipy.linalg.lapack import dgeev
    work = fl._geev_work(grid[0].shape[0], True)
    bare = [lambda: fl.flutter(case, vary, rng, points),
            lambda: [np.linalg.eig(A) for A in grid],
            lambda: ([np.linalg.eig(A) for A in solved], [np.linalg.eigvals(A) for A in spectra]),
            # the routine itself, as the sweep calls it (twbgen.flutter._geev)
            lambda: [dgeev(A, compute_vl=0, lwork=work) for A in grid]]
    if modal is not None:
        bare.append(lambda: [np.linalg.eigh(C) for C in modal])
    sweep, bare_grid, bare_all, bare_geev, *bare_modal = interleaved_best_of(bare, repeat, rounds=rounds)
    paired = sorted(r[0] / r[1] for r in rounds)
    out = {"case": name, "points": points, "solves": len(solved), "spectra": len(spectra), "states": grid[0].shape[0],
           "sweep_s": sweep, "bare_grid_s": bare_grid, "bare_all_s": bare_all,
           "ratio_grid": sweep / bare_grid, "ratio_all": sweep / bare_all,
           "bare_geev_s": bare_geev, "ratio_geev": sweep / bare_geev,
           "ratio_grid_paired_median": paired[len(paired) // 2] if len(paired) % 2
           else 0.5 * (paired[len(paired) // 2 - 1] + paired[len(paired) // 2]),
           "critical": result.critical, "instability": result.instability}
    if bare_modal:
        out.update({"bare_modal_s": bare_modal[0], "ratio_grid_with_modal": sweep / (bare_grid + bare_modal[0])})
    if scale and points * scale <= 250:
        big = points * scale
        _, grid_big, _ = _grid_matrices(fl, case, vary, rng, big)
        sweep_small, sweep_big, bare_big = interleaved_best_of([
            lambda: fl.flutter(case, vary, rng, points),
            lambda: fl.flutter(case, vary, rng, big),
            lambda: [np.linalg.eig(A) for A in grid_big]], repeat)
        per_point = (sweep_big - sweep_small) / (big - points)
        out.update({"points_big": big, "sweep_big_s": sweep_big, "bare_big_s": bare_big,
                    "ratio_big": sweep_big / bare_big, "per_point_s": per_point,
                    "fixed_s": sweep_small - points * per_point, "eig_per_point_s": bare_big / big})
    return out


BIFURCATIONS = [
    ("Table 4-3 bifurcation over speed", "table_4_3_cas_m75", "speed", (105.0, 130.0), 6, None),
    ("NREL 5-MW bifurcation over rotor speed", "nrel5mw_flutter", "omega", (2.6, 3.2), 7, 100.0),
]


def bench_bifurcation(name, example, vary, rng, steps, t_end, repeat=3, clock=time.process_time):
    """The whole bifurcation call against the time integrations inside it
    (timed in the same run: their own run-to-run spread, a few per cent of
    0.2-2 s integrations, would otherwise swamp the rest); best of 3 of the
    remainder."""
    import twbgen
    from twbgen import nonlinear as nl
    from twbgen import prepared_nonlinear
    from twbgen.case import example_path
    case = twbgen.load_case(example_path(example))
    original = nl.simulate
    inside = [0.0]

    def timed(*args, **kwargs):
        t0 = clock()
        try:
            return original(*args, **kwargs)
        finally:
            inside[0] += clock() - t0

    def full():
        prepared_nonlinear.clear_cache()          # the whole cost of one command: the model prepared too
        return twbgen.bifurcation(case, vary=vary, range=rng, steps=steps, t_end=t_end)
    full()                                        # compile / warm up
    best = None
    nl.simulate = timed
    try:
        for _ in range(repeat):
            inside[0] = 0.0
            t0 = clock()
            result = full()
            whole = clock() - t0
            if best is None or whole - inside[0] < best[0] - best[1]:
                best = (whole, inside[0])
    finally:
        nl.simulate = original
    whole, bare = best
    return {"case": name, "steps": steps, "bifurcation_s": whole, "integrations_s": bare,
            "per_step_overhead_s": (whole - bare) / steps, "ratio": whole / bare,
            "responses": list(result.response)}


def interleaved_best_of(fns, repeat=5, clock=time.process_time, rounds=None):
    """Best of ``repeat`` runs of each of ``fns``, run in turn (a, b, c, a,
    b, c, ...) so that load changes of a shared machine reach all of them;
    ``rounds`` (a list) receives each round's times."""
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        times = []
        for i, fn in enumerate(fns):
            t0 = clock()
            fn()
            times.append(clock() - t0)
            best[i] = min(best[i], times[-1])
        if rounds is not None:
            rounds.append(times)
    return best


def _child_cpu(run):
    """CPU time (user + system) of the child process ``run`` starts."""
    before = os.times()
    run()
    after = os.times()
    return (after.children_user - before.children_user) + (after.children_system - before.children_system)


def bench_cold_start(repeat=3, args=DEMO):
    """``twbgen <args>`` (the demo) in a fresh process: empty Numba cache vs filled."""
    exe = pathlib.Path(sys.executable).with_name("twbgen")
    cmd = [str(exe)] + args if exe.exists() else [sys.executable, "-m", "twbgen"] + args
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="twbgen-cold-"))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp / "cache"))

    def run():
        subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        colds = []
        for _ in range(repeat):
            shutil.rmtree(tmp / "cache", ignore_errors=True)
            colds.append(_child_cpu(run))
        warm = min(_child_cpu(run) for _ in range(repeat))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"cold_s": min(colds), "warm_s": warm, "ratio": min(colds) / warm}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--no-cold", action="store_true", help="skip the cold-start measurement")
    ap.add_argument("--json", action="store_true")
    opts = ap.parse_args(argv)
    cases, fl = sweeps()
    results = {"sweeps": [bench_sweep(*c, fl) for c in cases],
               "bifurcations": [bench_bifurcation(*b) for b in BIFURCATIONS]}
    if not opts.no_cold:
        results["cold_start"] = bench_cold_start()
        results["cold_start_rotating"] = bench_cold_start(args=ROTATING)
    if opts.json:
        print(json.dumps(results))
        return 0
    for r in results["sweeps"]:
        print(f"{r['case']} ({r['points']} points, {r['solves']} solves + {r['spectra']} spectra, {r['states']} states): sweep "
              f"{r['sweep_s'] * 1e3:.1f} ms; bare eigen-solves {r['bare_grid_s'] * 1e3:.1f} ms (grid), "
              f"{r['bare_all_s'] * 1e3:.1f} ms (all); ratio {r['ratio_grid']:.2f} (grid), "
              f"{r['ratio_all']:.2f} (all) (target <= 1.5); median of the rounds' ratios "
              f"{r['ratio_grid_paired_median']:.2f} (grid); {r['instability']} at {r['critical']:.6g}")
        print(f"    against LAPACK's geev called directly on the grid's matrices (the sweep's own solver, "
              f"without numpy.linalg.eig's handling around each call: {r['bare_geev_s'] * 1e3:.1f} ms): "
              f"ratio {r['ratio_geev']:.2f}")
        if "bare_modal_s" in r:
            print(f"    with the modal basis's eigen-solves ({r['bare_modal_s'] * 1e3:.1f} ms, LAPACK's eigh of the "
                  f"structure at every point) counted as bare solves too: ratio {r['ratio_grid_with_modal']:.2f}")
        if "ratio_big" in r:
            print(f"    at {r['points_big']} points: ratio {r['ratio_big']:.2f} (grid); the sweep = "
                  f"{r['fixed_s'] * 1e3:.1f} ms fixed + {r['per_point_s'] * 1e6:.0f} us a point "
                  f"(the eigen-solve: {r['eig_per_point_s'] * 1e6:.0f} us a point)")
    for r in results["bifurcations"]:
        print(f"{r['case']} ({r['steps']} steps): bifurcation {r['bifurcation_s']:.3f} s; its integrations "
              f"{r['integrations_s']:.3f} s; ratio {r['ratio']:.3f}; "
              f"{r['per_step_overhead_s'] * 1e3:.1f} ms per step besides integration")
    if "cold_start" in results:
        c = results["cold_start"]
        print(f"cold start (`make demo` command, CPU time, empty Numba cache): {c['cold_s']:.1f} s; warm cache "
              f"{c['warm_s']:.2f} s; ratio {c['ratio']:.1f}")
        c = results["cold_start_rotating"]
        print(f"    the NREL 5-MW rotor-speed command (its first use of twbgen.small_eigh): {c['cold_s']:.1f} s; "
              f"warm cache {c['warm_s']:.2f} s; ratio {c['ratio']:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
