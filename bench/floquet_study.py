"""Floquet multipliers of the Table 4-3 wing's LCOs vs speed (docs/nonlinear.md
section 6).  `PYTHONPATH=. .venv/bin/python bench/floquet_study.py [--quick]`.

For each ply angle and speed: settle the LCO (RK4, continuation: each speed
starts from the previous orbit), refine it by Newton shooting, Floquet
multipliers from the variational equations; also the linear eigenvalues of
the reduced state matrix (is a second branch unstable?).  Writes
bench/floquet_study.json and docs/figures/lco_floquet_multipliers.png."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from twbgen import floquet as fq
from twbgen.case import example_path, load_case
from twbgen.errors import NumericalError
from twbgen.structure import structural_model

ROOT = Path(__file__).resolve().parents[1]
_ORBITS = {}      # (angle, speed) -> orbit point, m = 7, no condensation


def row_of(angle, v, r, model, condensation):
    """Summary of one Floquet result."""
    mu = r.nontrivial
    labs = r.nontrivial_labels
    k = int(np.argmax(np.abs(mu)))
    fl = [j for j, lab in enumerate(labs) if "C" not in lab]
    jf = fl[int(np.argmax(np.abs(mu[fl])))] if fl else None
    lam, llab = fq.linear_branches(model)
    unstable = [(complex(x), b) for x, b in zip(lam, llab) if x.real > 1e-9 * abs(x)]
    return {"angle": angle, "speed": float(v), "modes": model.m, "condensation": condensation,
            "period": r.period, "frequency_hz": 1.0 / r.period, "trivial_error": r.trivial_error,
            "newton_residual": r.residuals[-1],
            "max_nontrivial_abs": float(abs(mu[k])), "max_nontrivial_angle_deg": float(np.degrees(np.angle(mu[k]))),
            "max_nontrivial_label": labs[k],
            "max_flutter_plane_abs": float(abs(mu[jf])) if jf is not None else None,
            "max_flutter_plane_angle_deg": float(np.degrees(np.angle(mu[jf]))) if jf is not None else None,
            "max_flutter_plane_label": labs[jf] if jf is not None else None,
            "min_distance_to_minus_1": float(np.min(np.abs(mu + 1.0))),
            "multipliers": [[float(abs(z)), float(np.degrees(np.angle(z))), lab]          # the 10 largest
                            for z, lab in zip(r.multipliers[:10], r.labels[:10])],
            "linear_unstable": [[u.real, u.imag, b] for u, b in unstable],
            "linear_top": [[complex(x).real, complex(x).imag, b] for x, b in zip(lam[:4], llab[:4])]}


def orbit_amplitude(model, x0, period):
    """Tip flap half peak-to-peak over one period of the orbit (DOP853)."""
    from scipy.integrate import solve_ivp
    sol = solve_ivp(lambda t, x: model.rhs(x), (0.0, period), x0, method="DOP853", rtol=1e-10, atol=1e-13,
                    t_eval=np.linspace(0.0, period, 400))
    return 0.5 * float(np.ptp(model.tip(sol.y.T)[:, 0]))


def sweep(angle, start, speeds, modes=None, condensation="none"):
    """Settle the LCO at ``start`` (RK4 from 1e-6, 150 s), then follow it
    over ``speeds`` by Newton continuation."""
    case = load_case(example_path("table_4_3_cas_m75"), {"structure.box.ply_angle_deg": float(angle)})
    struct = structural_model(case)
    t0 = time.time()
    r0 = fq.lco_floquet(case, start, t_end=150.0, modes=modes, condensation=condensation, struct=struct)
    res = fq.continuation(case, speeds, r0.result.x0, r0.result.period, modes=modes, condensation=condensation,
                          struct=struct)
    rows = []
    for v, r, model in res:
        row = row_of(angle, v, r, model, condensation)
        row["tip_flap_amplitude"] = orbit_amplitude(model, r.x0, r.period)
        if modes is None and condensation == "none":
            _ORBITS[(angle, float(v))] = r.x0
        rows.append(row)
    last = res[-1][0] if res else None
    print(f"  {angle} m={modes or 7} {condensation}: {len(res)} speeds {speeds[0]:g}..{last} in "
          f"{time.time() - t0:.0f} s", file=sys.stderr)
    for row in rows[:: max(1, len(rows) // 12)] + rows[-1:]:
        print(f"    {row['speed']:6.1f} f={row['frequency_hz']:.3f} amp={row['tip_flap_amplitude']:.4f} "
              f"triv={row['trivial_error']:.0e} max|mu|={row['max_nontrivial_abs']:.5f}"
              f"@{row['max_nontrivial_angle_deg']:.1f}({row['max_nontrivial_label']}) "
              f"F/T={row['max_flutter_plane_abs']:.4f}({row['max_flutter_plane_label']}) "
              f"lin.unstable={len(row['linear_unstable'])}", file=sys.stderr)
    return rows


def crossings(rows):
    """First speed where a non-trivial multiplier leaves the unit circle."""
    for a, b in zip(rows[:-1], rows[1:]):
        if a["max_nontrivial_abs"] < 1.0 <= b["max_nontrivial_abs"]:
            return {"between": [a["speed"], b["speed"]], "angle_deg": b["max_nontrivial_angle_deg"],
                    "label": b["max_nontrivial_label"], "abs": [a["max_nontrivial_abs"], b["max_nontrivial_abs"]]}
    return None


def check_by_simulation(angle, speed, x0, t_end=400.0):
    """Long RK4 run from ``x0``; classification of its last half."""
    from twbgen import nonlinear as nl
    from twbgen.lco import classify
    case = load_case(example_path("table_4_3_cas_m75"), {"structure.box.ply_angle_deg": float(angle),
                                                         "operating.speed": float(speed)})
    model = nl.reduced_model(case)
    sim = nl.simulate(model, t_end, x0=x0, save_dt=5 * model.default_step(t_end))
    out = {}
    for tt in (40.0, t_end):
        k = np.searchsorted(sim.t, tt)
        sub = nl.Simulation(sim.t[:k], sim.tip_flap[:k], sim.tip_twist[:k], sim.states[:k], sim.status,
                            sim.stop_time, sim.dt, "rk4")
        resp, det = classify(sub)
        out[f"{tt:g} s"] = [resp, det["period"]]
    print(f"  simulation {angle} {speed:g} m/s from the nearby orbit: {out}", file=sys.stderr)
    return {"angle": angle, "speed": speed, "classification": out}


def linear_scan(angle, speeds, modes=None):
    """Linear eigenvalues only (no LCO needed) over a wider range."""
    from twbgen import nonlinear as nl
    case = load_case(example_path("table_4_3_cas_m75"), {"structure.box.ply_angle_deg": float(angle)})
    struct = structural_model(case)
    out = []
    for v in speeds:
        model = nl.reduced_model(case.with_overrides({"operating.speed": float(v)}), modes=modes, struct=struct,
                                 nonlinear=False)
        lam, lab = fq.linear_branches(model)
        out.append({"angle": angle, "speed": float(v), "modes": model.m,
                    "branches": [[complex(l).real, complex(l).imag, b] for l, b in zip(lam, lab)]})
    return out


# our equivalents of the thesis's speeds (docs/nonlinear.md section 6): periodic, quasi-periodic, chaotic
THESIS_EQUIVALENT = {-75: (109.20, 120.34, 124.80), -60: (124.78, 136.66)}


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    for angle, mk, col in ((-75, "o", "C0"), (-60, "s", "C3")):
        rr = [r for r in rows if r["angle"] == angle and r["modes"] == 7 and r["condensation"] == "none"]
        if not rr:
            continue
        v = np.array([r["speed"] for r in rr])
        a = np.array([r["max_nontrivial_abs"] for r in rr])
        stable = a < 1.0
        ax[0].semilogy(v[stable], 1.0 - a[stable], mk + "-", ms=3, color=col,
                       label=f"{angle} deg (largest: chordwise 1C/2C)")
        ax[1].plot(v, [r["max_flutter_plane_abs"] for r in rr], mk + "-", ms=3, color=col,
                   label=f"{angle} deg, largest bending/torsion")
        for k, vt in enumerate(THESIS_EQUIVALENT[angle]):
            for x in ax:
                x.axvline(vt, color=col, lw=0.6, ls=(":" if k == 0 else "--" if k == 1 else "-."))
        if (~stable).any():
            vc = v[np.argmax(~stable)]
            ax[0].annotate(f"|mu| > 1 at {vc:g}", (vc - 12, 1.1e-3 if angle == -75 else 1.5e-3), fontsize=7, color=col)
    ax[0].set(xlabel="speed (m/s)", ylabel="1 - max |mu| (non-trivial)",
              title="distance of the LCO's multipliers from the unit circle")
    ax[1].axhline(1.0, color="k", lw=0.6)
    ax[1].set(xlabel="speed (m/s)", ylabel="|mu|", ylim=(0, 1.2),
              title="bending-torsion multipliers")
    fig.suptitle("Table 4-3 wing LCO, m = 7; vertical lines: our equivalents of the thesis speeds (P : , Q - - , C -.)", fontsize=9)
    for x in ax:
        x.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _rounded(x, digits=7):
    """Floats to ``digits`` significant digits (a smaller JSON)."""
    if isinstance(x, float):
        return float(f"{x:.{digits}g}")
    if isinstance(x, dict):
        return {k: _rounded(v, digits) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_rounded(v, digits) for v in x]
    return x


def main(argv=None):
    args = argv or sys.argv[1:]
    if "--plot-only" in args:
        d = json.loads((ROOT / "bench" / "floquet_study.json").read_text())
        plot(d["lco"], ROOT / "docs" / "figures" / "lco_floquet_multipliers.png")
        return
    quick = "--quick" in args
    st = 1.0 if quick else 0.5
    rows = []
    # -60: the branch folds just above 142.5 m/s (Newton continuation stops there)
    m75 = sweep(-75, 110.0, np.arange(110.0, 156.0 + 1e-9, st))
    m60 = sweep(-60, 110.0, np.arange(110.0, 142.5 + 1e-9, st))
    m75_9 = sweep(-75, 110.0, np.arange(110.0, 150.0 + 1e-9, 1.0), modes=9)
    m60_9 = sweep(-60, 110.0, np.arange(110.0, 142.0 + 1e-9, 1.0), modes=9)
    m75_ax = sweep(-75, 112.0, np.arange(112.0, 150.0 + 1e-9, 1.0), condensation="axial")
    rows = m75 + m60 + m75_9 + m60_9 + m75_ax
    cross = {}
    for name, rr in (("-75 m7", m75), ("-60 m7", m60), ("-75 m9", m75_9), ("-60 m9", m60_9), ("-75 axial", m75_ax)):
        cross[name] = crossings(rr)
        print(f"  first crossing {name}: {cross[name]}", file=sys.stderr)
    orbit = {(r["angle"], r["speed"]): r for r in rows}
    sims = []
    # stable but weakly damped (|mu| = 0.990) at -60 deg, 140 m/s; past the crossings
    for angle, rr, v_from, v in ((-60, m60, 135.0, 140.0), (-60, m60, 142.5, 143.0), (-75, m75, 150.0, 156.0)):
        x0 = _orbit_point(angle, v_from, rr)
        if x0 is not None:
            sims.append(check_by_simulation(angle, v, x0))
    lin = linear_scan(-75, np.arange(100.0, 160.0 + 1e-9, 5.0)) + linear_scan(-60, np.arange(100.0, 160.0 + 1e-9, 5.0))
    for s in lin:
        b = s["branches"]
        uns = [x for x in b if x[0] > 1e-9 * abs(complex(x[0], x[1]))]
        print(f"  linear {s['angle']} {s['speed']:g} m={s['modes']}: unstable "
              f"{[(round(x[0], 4), round(x[1], 2), x[2]) for x in uns]} next "
              f"{[(round(x[0], 4), round(x[1], 2), x[2]) for x in b[len(uns):len(uns) + 3]]}", file=sys.stderr)
    (ROOT / "bench" / "floquet_study.json").write_text(json.dumps(_rounded({"lco": rows, "crossings": cross,
                                                                            "simulations": sims, "linear": lin})))
    plot(rows, ROOT / "docs" / "figures" / "lco_floquet_multipliers.png")


def _orbit_point(angle, speed, rows):
    return _ORBITS.get((angle, speed))


if __name__ == "__main__":
    main()
