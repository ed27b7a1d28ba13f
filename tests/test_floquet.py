"""Floquet multipliers of periodic orbits (twbgen.floquet)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from twbgen import floquet as fq
from twbgen.case import example_path, load_case

MU, W, B, DAMP = 0.3, 2.0, 0.5, 0.7


def stuart_landau():
    """``z' = (mu + i w) z - (1 + i b)|z|^2 z`` plus a slave coordinate
    ``u' = -c u + x^2``: orbit ``|z| = sqrt(mu)``, period ``2 pi / (w - b mu)``,
    multipliers 1, ``exp(-2 mu T)`` (radial) and ``exp(-c T)`` (triangular
    Jacobian)."""
    def rhs(s):
        x, y, u = s
        r2 = x * x + y * y
        return np.array([MU * x - W * y - r2 * (x - B * y), W * x + MU * y - r2 * (y + B * x), -DAMP * u + x * x])

    def jac(s):
        x, y, u = s
        r2 = x * x + y * y
        return np.array([[MU - r2 - 2 * x * (x - B * y), -W - 2 * y * (x - B * y) + B * r2, 0.0],
                         [W - 2 * x * (y + B * x) - B * r2, MU - r2 - 2 * y * (y + B * x), 0.0],
                         [2 * x, 0.0, -DAMP]])
    return rhs, jac


def test_stuart_landau_multipliers_closed_form():
    rhs, jac = stuart_landau()
    T = 2 * math.pi / (W - B * MU)
    # a point off the orbit and a wrong period: Newton shooting has to find it
    x0 = np.array([1.1 * math.sqrt(MU), 0.0, 0.2])
    r = fq.floquet(rhs, jac, x0, 1.05 * T, c=np.array([0.0, 1.0, 0.0]))
    assert r.residuals[-1] < 1e-10
    assert abs(r.period - T) < 1e-9 * T
    assert abs(math.hypot(r.x0[0], r.x0[1]) - math.sqrt(MU)) < 1e-9
    expected = np.sort([1.0, math.exp(-2 * MU * T), math.exp(-DAMP * T)])[::-1]
    assert np.allclose(np.sort(r.multipliers.real)[::-1], expected, rtol=0, atol=1e-6)
    assert np.abs(r.multipliers.imag).max() < 1e-6
    assert r.trivial_error < 1e-6 and r.stable


def test_stuart_landau_unstable_orbit():
    """Same orbit, time reversed: the multipliers invert (the orbit repels)."""
    rhs, jac = stuart_landau()
    T = 2 * math.pi / (W - B * MU)
    r = fq.floquet(lambda s: -rhs(s), lambda s: -jac(s), np.array([math.sqrt(MU), 0.0, 0.0]), T,
                   c=np.array([0.0, 1.0, 0.0]))
    assert abs(r.period - T) < 1e-9 * T
    assert abs(abs(r.max_nontrivial) - math.exp(DAMP * T)) < 1e-6 * math.exp(DAMP * T)
    assert not r.stable


@pytest.fixture(scope="module")
def wing_lco():
    return fq.lco_floquet(load_case(example_path("table_4_3_cas_m75")), 112.0, t_end=60.0)


def test_model_jacobian_matches_finite_differences(wing_lco):
    rhs, jac = fq.model_functions(wing_lco.model)
    x = wing_lco.result.x0
    h = 1e-6 * max(1.0, np.abs(x).max())
    Jfd = np.array([(rhs(x + h * e) - rhs(x - h * e)) / (2 * h) for e in np.eye(x.size)]).T
    J = jac(x)
    assert np.abs(J - Jfd).max() < 1e-7 * np.abs(J).max()


def test_wing_lco_at_112_is_floquet_stable(wing_lco):
    """-75 deg wing, 112 m/s (1.036 V_f): the period-1 LCO is stable.  The
    trivial multiplier is 1 to 1e-4 (we get ~1e-12); the largest non-trivial
    ones are the chordwise modes 1C, 2C (|mu| ~ 0.996-0.998: the air hardly
    damps them), the bending-torsion (F/T) ones are below 0.6."""
    r = wing_lco.result
    assert r.residuals[-1] < 1e-9
    assert r.trivial_error < 1e-4
    assert 3.7 < 1.0 / r.period < 3.9
    mu = r.nontrivial
    assert np.all(np.abs(mu) < 1.0)
    labs = r.nontrivial_labels
    top = np.argsort(-np.abs(mu))[:4]
    assert sorted(labs[k] for k in top) == ["1C", "1C", "2C", "2C"]
    assert 0.99 < abs(mu[top[0]]) < 0.999
    ft = [abs(z) for z, lab in zip(mu, labs) if "C" not in lab]
    assert max(ft) < 0.6
    # one unstable linear branch (1F-1T flutter); the others damped
    lam = wing_lco.linear_eigenvalues
    assert lam[0].real > 0 and np.all(lam[1:].real < 0)
    # the tip flap amplitude of the LCO (docs/nonlinear.md: 0.0240 m at 112 m/s)
    assert abs(wing_lco.tip_flap_amplitude - 0.0240) < 5e-4
