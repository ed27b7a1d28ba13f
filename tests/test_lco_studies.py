"""Slow LCO studies (`make validate`): the Table 4-3 wing above flutter at
the thesis's fractions of the flutter speed (docs/nonlinear.md section 6)."""
from __future__ import annotations

import numpy as np
import pytest

from twbgen.case import example_path, load_case
from twbgen.flutter import flutter
from twbgen.lco import bifurcation, lco

pytestmark = pytest.mark.slow

# ply angle: thesis flutter speed, thesis speeds (4.2.2.3.1)
THESIS = {-75: (97.0, (98.0, 108.0, 112.0)), -60: (107.0, (106.0, 126.0, 138.0))}


@pytest.mark.parametrize("angle", sorted(THESIS))
def test_supercritical_lco_at_thesis_fractions(angle):
    vft, speeds = THESIS[angle]
    case = load_case(example_path("table_4_3_cas_m75"), {"structure.box.ply_angle_deg": float(angle)})
    vf = flutter(case, "speed", (60.0, 140.0), points=17).critical
    amps = []
    for v in speeds:
        r = lco(case, "speed", v / vft * vf, t_end=100.0)
        if v > vft:
            # thesis: periodic, quasi-periodic, chaotic; ours stays periodic (documented)
            assert r.response == "periodic" and r.settled
            amps.append(r.tip_flap_amplitude)
        else:
            assert r.response == "decaying"
    assert amps == sorted(amps)


def test_bifurcation_is_supercritical_at_the_flutter_speed():
    case = load_case(example_path("table_4_3_cas_m75"))
    b = bifurcation(case, "speed", (104.0, 124.0), steps=6, t_end=80.0)
    assert b.response[:2] == ["decaying", "decaying"]
    assert all(r == "periodic" for r in b.response[2:])
    assert b.tip_flap_amplitude[2:] == sorted(b.tip_flap_amplitude[2:])


def test_condensed_reduction_has_no_limit_cycle():
    """With the unkept directions condensed the -75 deg wing leaves the
    validity limit instead of settling (docs/nonlinear.md: the thesis-style
    LCO amplitude comes from the locking of the modes-only reduction)."""
    case = load_case(example_path("table_4_3_cas_m75"))
    r = lco(case, "speed", 120.0, t_end=60.0, condensation="all")
    assert r.response == "divergent" and r.stop_time < 60.0


# ---------------------------------------------------------------- Floquet (docs/nonlinear.md section 6)
def _nontrivial_with_labels(r):
    return list(zip(r.nontrivial, r.nontrivial_labels))


@pytest.mark.parametrize("angle,speeds", [(-75, (109.2, 120.34, 124.8)), (-60, (124.78, 136.66))])
def test_lco_is_floquet_stable_at_the_thesis_fractions(angle, speeds):
    """At our equivalents of the thesis's quasi-periodic and chaotic speeds
    the period-1 LCO is stable: every non-trivial multiplier inside the unit
    circle, those of the bending-torsion modes below 0.75 (the largest, at
    109.2 m/s, the radial one of the Hopf normal form), the largest ones
    (within 1.5 % of the circle) the chordwise modes the air hardly damps."""
    from twbgen import floquet as fq
    case = load_case(example_path("table_4_3_cas_m75"), {"structure.box.ply_angle_deg": float(angle)})
    for v in speeds:
        lf = fq.lco_floquet(case, v, t_end=100.0)             # settled from 1e-6, as in the table
        r = lf.result
        assert r.trivial_error < 1e-8
        mu = _nontrivial_with_labels(r)
        assert max(abs(z) for z, _ in mu) < 0.999
        ft = max((z for z, lab in mu if "C" not in lab), key=abs)
        assert abs(ft) < 0.75
        if abs(ft) > 0.6:
            # near the Hopf point the radial (amplitude) multiplier is real and
            # follows the normal form exp(-2 sigma T), sigma the linear growth rate
            assert abs(ft.imag) < 1e-9
            assert abs(ft.real - np.exp(-2 * lf.linear_eigenvalues[0].real * r.period)) < 0.03
        zmax, lab = max(mu, key=lambda p: abs(p[0]))
        assert "C" in lab and abs(zmax) > 0.985


def test_minus_60_neimark_sacker_and_quasi_periodic_response():
    """-60 deg: the LCO followed from 135 m/s loses stability between 142.0
    and 142.5 m/s (1.34 V_f) by a complex pair (2C-dominated, at about
    +-25 deg): a Neimark-Sacker bifurcation; the RK4 response at 143 m/s is
    quasi-periodic, at 140 m/s (|mu| = 0.990) periodic once settled."""
    from twbgen import floquet as fq
    from twbgen import nonlinear as nl
    from twbgen.lco import classify
    case = load_case(example_path("table_4_3_cas_m75"), {"structure.box.ply_angle_deg": -60.0})
    first = fq.lco_floquet(case, 135.0, t_end=150.0)
    res = fq.continuation(case, np.arange(135.0, 142.51, 0.5), first.result.x0, first.result.period)
    big = {v: max(_nontrivial_with_labels(r), key=lambda p: abs(p[0])) for v, r, _ in res}
    assert abs(big[142.0][0]) < 1.0 < abs(big[142.5][0])
    assert 15.0 < abs(np.degrees(np.angle(big[142.5][0]))) < 35.0
    orbit = {v: r.x0 for v, r, _ in res}
    for v, start, expected in ((140.0, 135.0, "periodic"), (143.0, 142.5, "quasi-periodic")):
        model = nl.reduced_model(case.with_overrides({"operating.speed": v}))
        sim = nl.simulate(model, 400.0, x0=orbit[start], save_dt=5 * model.default_step(400.0))
        assert classify(sim)[0] == expected
