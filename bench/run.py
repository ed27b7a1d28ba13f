"""Benchmarks (``make bench``), reported as ratios against a baseline run in
the same process, never as asserted wall-clock times.

structural assembly: generated Numba kernel versus the same term tables
evaluated with ``sympy.lambdify`` + NumPy at every quadrature point.
"""
from __future__ import annotations

import time

import numpy as np
import sympy as sp


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_assembly():
    import twbgen
    from derive import energy, produce_structure
    from twbgen.structure import structural_model
    case = twbgen.load_case(__import__("twbgen.case", fromlist=["x"]).example_path("table_4_3_cas_m75"))
    model = structural_model(case)          # compiles
    from twbgen_generated import structure_assembly as gen
    args = (model.B, model.w, model.a, model.inertia, np.zeros_like(model.w), 0.0)
    kernel = best_of(lambda: gen.assemble_all_shear(*args))
    _, ops = produce_structure.assembly_expressions("all_shear")
    symbols = [energy.STIFFNESS[i, j] for i in range(8) for j in range(i, 8)]
    symbols += [energy.INERTIA[n] for n in energy.INERTIA_NAMES] + [sp.Symbol("cf", real=True), sp.Symbol("Omega", real=True)]
    funcs = {name: [(t.test, t.trial, sp.lambdify(symbols, t.coeff, "numpy")) for t in ops[name]] for name in ops}
    N = model.trial_functions

    def numpy_assembly():
        upper = [model.a[:, i, j] for i in range(8) for j in range(i, 8)]
        values = upper + [model.inertia[:, k] for k in range(model.inertia.shape[1])] + [np.zeros_like(model.w), 0.0]
        out = {}
        for name, terms in funcs.items():
            mat = np.zeros_like(model.M)
            for (fi, di), (fj, dj), f in terms:
                c = np.broadcast_to(f(*values), model.w.shape) * model.w
                mat[fi * N:(fi + 1) * N, fj * N:(fj + 1) * N] += np.einsum(
                    "p,kp,lp->kl", c, model.B[fi, di], model.B[fj, dj])
            out[name] = mat
        return out
    baseline = best_of(numpy_assembly)
    ref = numpy_assembly()
    assert np.allclose(ref["K"], model.K, rtol=1e-9, atol=1e-6 * np.abs(model.K).max())
    print(f"structural assembly (Table 4-3 wing, N = {N}, {model.w.size} points): "
          f"lambdify+NumPy {baseline * 1e3:.2f} ms, generated kernel {kernel * 1e3:.3f} ms, "
          f"speed-up x{baseline / kernel:.1f}")


def table_4_12_wing():
    from twbgen.case import case_from_dict
    return case_from_dict({
        "title": "Table 4-12 CAS wing, -75 deg, compressible",
        "structure": {"kind": "box", "length": 10.0,
                      "box": {"layup": "CAS", "ply_angle_deg": -75.0, "width": 0.757, "height": 0.12,
                              "wall_thickness": 0.03},
                      "material": {"E1": 206.8e9, "E2": 5.17e9, "E3": 5.17e9, "G12": 3.1e9, "G13": 3.1e9,
                                   "G23": 2.55e9, "nu12": 0.25, "nu13": 0.25, "nu23": 0.25, "density": 1528.0}},
        "aero": {"model": "indicial", "a": -0.3, "lift_slope": "2d"},
        "operating": {"mach": 0.5},
        "solver": {"trial_functions": 9, "modes": 7},
    })


def bench_flutter_sweep(points=200):
    """Issue 4: a 200-point compressible sweep (m = 7) against the bare 200
    eigen-solves of the same state matrices, in the same process."""
    from twbgen.aeroelastic import build_system
    from twbgen.flutter import flutter, set_parameter
    case = table_4_12_wing()
    flutter(case, "mach", (0.3, 0.85), points=5)          # compile and warm up
    # best of 3 for both: single timings on a shared 2-core machine gave
    # ratios from 0.24 to 14.6
    result = flutter(case, "mach", (0.3, 0.85), points=points)
    sweep = best_of(lambda: flutter(case, "mach", (0.3, 0.85), points=points), repeat=3)
    values = np.linspace(0.3, 0.85, points)
    matrices = [build_system(set_parameter(case, "mach", v)).A for v in values]

    def bare_solves():
        for A in matrices:
            np.linalg.eig(A)
    bare = best_of(bare_solves, repeat=3)
    print(f"flutter sweep (Table 4-12 wing, indicial, m = 7, {points} points, {matrices[0].shape[0]} states): "
          f"{sweep:.2f} s; bare eigen-solves {bare:.2f} s; ratio {sweep / bare:.2f} (target <= 3); "
          f"result {result.instability} at M = {result.critical}")


def bench_nonlinear_rhs():
    """Issue 5: generated reduced right-hand side vs the same one through
    lambdify + NumPy, and simulated seconds per wall second (RK4)."""
    import pathlib
    import sys
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests"))
    from test_nonlinear_bench import measure
    for name, speed in (("table_4_3_cas_m75", 112.0), ("table_4_12_cas_m75", 200.0)):
        r = measure(name, speed)
        print(f"nonlinear RHS ({name}, {r['states']} states): generated {r['generated_us']:.2f} us, "
              f"lambdify+NumPy {r['lambdify_us']:.1f} us, speed-up x{r['speedup']:.0f} (target >= 50); "
              f"{r['simulated_per_wall']:.1f} simulated s per wall s at dt = {r['dt']:.2e} s")


if __name__ == "__main__":
    bench_assembly()
    bench_flutter_sweep()
    bench_nonlinear_rhs()
