"""Refinement of the critical point (:func:`twbgen.flutter._refine`): inverse
quadratic interpolation of the branch's growth rate, its eigenvalue at each
point from inverse iteration and Newton's method on the bordered
eigen-system (no full eigen-decomposition), the spectrum (eigenvalues only,
or one full eigen-decomposition where they do not decide the branch) at the
point accepted, and Brent's method (the former refinement, to 1e-6
relative) wherever that fails."""
import importlib

import numpy as np
import pytest
from scipy.optimize import brentq

import twbgen
from twbgen.case import example_path

fl = importlib.import_module("twbgen.flutter")

SWEEPS = [
    ("table_4_3_cas_m75", "speed", (20.0, 150.0), 53, {}),
    ("table_4_3_cas_m75", "speed", (20.0, 150.0), 27, {}),
    ("nrel5mw_flutter", "omega", (1.5, 3.5), 41, {}),
    ("nrel5mw_flutter", "omega", (1.5, 3.5), 21, {}),
    # the modal basis is solved anew at each rotor speed and is not continuous
    # in it here (near-repeated modes): A(P) in those coordinates jumps, its
    # eigenvalues do not
    ("table_4_8_blade_m75", "omega", (1.0, 5.0), 41, {"structure.box.ply_angle_deg": -90.0}),
]


def _run(name, vary, rng, points, overrides, monkeypatch, brent=False, spectra=None):
    """The sweep's result, its bracket, and the parameter values of the
    eigen-solves after the grid's (the refinement's); ``spectra``, a list,
    receives those of the eigenvalue-only solves (:meth:`_Sweep.spectrum`)."""
    case = twbgen.load_case(example_path(name), overrides)
    brackets, solved = [], []
    refine, solve, spectrum = fl._refine, fl._Sweep.solve, fl._Sweep.spectrum

    def recording_refine(bracket, *args, **kwargs):
        brackets.append(bracket)
        return refine(bracket, *args, **kwargs)

    def recording_solve(self, A, values):
        solved.extend(float(v) for v in values)
        return solve(self, A, values)

    def recording_spectrum(self, A, value):
        if spectra is not None:
            spectra.append(float(value))
        return spectrum(self, A, value)
    monkeypatch.setattr(fl, "_refine", recording_refine)
    monkeypatch.setattr(fl._Sweep, "solve", recording_solve)
    monkeypatch.setattr(fl._Sweep, "spectrum", recording_spectrum)
    if brent:
        monkeypatch.setattr(fl, "CRITICAL_STEPS", 0)    # _secant_critical gives up: Brent's method
    result = fl.flutter(case, vary, rng, points)
    monkeypatch.undo()
    return result, brackets[0], solved[points:]


def _root(bracket):
    """``Re(lambda) = 0`` of the branch as :meth:`_Bracket.growth_at` chooses
    it, to round-off (Brent's method with tolerances at machine precision)."""
    return brentq(lambda v: bracket.growth_at(v)[0], bracket.lo, bracket.hi,
                  xtol=1e-13 * abs(bracket.hi), rtol=4 * np.finfo(float).eps)


@pytest.mark.parametrize("name, vary, rng, points, overrides", SWEEPS)
def test_refinement_is_accurate_with_one_spectrum(name, vary, rng, points, overrides, monkeypatch):
    """No full eigen-decomposition: the eigenvalues alone at the point
    accepted decide the branch's choice there; it is the one the full
    decomposition makes (:meth:`_Bracket.growth_at` on a fresh solve)."""
    spectra = []
    result, bracket, extra = _run(name, vary, rng, points, overrides, monkeypatch, spectra=spectra)
    assert extra == [] and spectra == [result.critical]
    scale = max(abs(bracket.lo), abs(bracket.hi))
    assert abs(result.critical - _root(bracket)) <= 2 * fl.CRITICAL_VTOL * scale
    lam = bracket.growth_at(result.critical)[1]
    assert result.frequency_rad_s == abs(lam.imag)
    del bracket.chosen[result.critical]                     # the full decomposition's choice
    bracket.solved.pop(result.critical, None)
    assert bracket.growth_at(result.critical)[1] == pytest.approx(lam, rel=1e-13, abs=0)


@pytest.mark.parametrize("name, vary, rng, points, overrides", SWEEPS[::2])
def test_full_solve_where_the_spectrum_does_not_decide(name, vary, rng, points, overrides, monkeypatch):
    """Where the eigenvalues alone do not decide the choice (here made so: any
    other eigenvalue counts as too near), one full eigen-decomposition at
    the point accepted decides it, as before: the same result."""
    result, _, _ = _run(name, vary, rng, points, overrides, monkeypatch)
    monkeypatch.setattr(fl, "PAIR_SEPARATION", np.inf)
    full, _, extra = _run(name, vary, rng, points, overrides, monkeypatch)
    assert extra == [full.critical] == [result.critical]
    assert full.frequency_rad_s == pytest.approx(result.frequency_rad_s, rel=1e-13)
    assert full.mode == result.mode


@pytest.mark.parametrize("name, vary, rng, points, overrides", SWEEPS)
def test_refinement_agrees_with_brent(name, vary, rng, points, overrides, monkeypatch):
    """Within Brent's tolerance (1e-6 relative) of the former refinement,
    which is the fallback (several full eigen-decompositions)."""
    newton, _, _ = _run(name, vary, rng, points, overrides, monkeypatch)
    brent, bracket, extra = _run(name, vary, rng, points, overrides, monkeypatch, brent=True)
    assert len(extra) > 1
    assert abs(brent.critical - _root(bracket)) <= 2e-6 * abs(bracket.hi)
    assert newton.critical == pytest.approx(brent.critical, rel=1e-6)
    assert newton.frequency_rad_s == pytest.approx(brent.frequency_rad_s, rel=1e-6)
    assert (newton.instability, newton.mode, newton.branch_labels) == \
        (brent.instability, brent.mode, brent.branch_labels)
    assert newton.growth_rates == brent.growth_rates         # the grid is untouched


def test_step_out_of_the_bracket_falls_back_to_brent(monkeypatch):
    """The typical section's growth rate jumps inside the bracket (a coarse
    grid across the hump): the interpolation leaves the sign change, Brent's
    method decides, as before."""
    calls = []
    secant = fl._secant_critical

    def recording(*args):
        calls.append(secant(*args))
        return calls[-1]
    monkeypatch.setattr(fl, "_secant_critical", recording)
    case = twbgen.load_case(example_path("typical_section_lee1999"))
    result = fl.flutter(case, "speed", (1.0, 300.0), 41)
    monkeypatch.undo()
    assert calls == [None]
    with monkeypatch.context() as m:
        m.setattr(fl, "CRITICAL_STEPS", 0)
        brent = fl.flutter(case, "speed", (1.0, 300.0), 41)
    assert result.critical == brent.critical and result.frequency_rad_s == brent.frequency_rad_s


def test_eigenpair_near_the_shift_from_any_start():
    """:func:`_eigenpair_near` finds the eigenvalue nearest the shift to
    round-off, from a start vector unrelated to its eigenvector."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(12, 12))
    lam = np.linalg.eigvals(A)
    k = int(np.argmax(lam.imag))
    others = np.delete(lam, k)
    shift = lam[k] + 1e-3 * np.min(np.abs(others - lam[k]))
    x, found, _ = fl._eigenpair_near(A, shift, rng.normal(size=12), 1.0)
    assert abs(found - lam[k]) <= 1e-12 * abs(lam[k])
    assert np.linalg.norm(A @ x - found * x) <= 1e-12 * np.linalg.norm(A) * np.linalg.norm(x)


def test_bordered_step_is_the_eigenvalue_derivative():
    """``beta`` of :func:`_bordered_solve` at an eigenpair is ``dlambda/dP``
    (first-order perturbation ``y^H A' x / y^H x``, ``y`` the left eigenvector)."""
    rng = np.random.default_rng(4)
    A, dA = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
    lam, X = np.linalg.eig(A)
    mu, Y = np.linalg.eig(A.T)
    k = int(np.argmax(lam.imag))
    x = X[:, k]
    y = np.conj(Y[:, int(np.argmin(np.abs(mu - lam[k])))])    # y^H A = lambda y^H
    p, alpha, beta = fl._bordered_solve(A, x, lam[k], x / np.vdot(x, x).real, dA)
    assert abs(alpha) < 1e-12 and np.linalg.norm(p) < 1e-12
    assert beta == pytest.approx(np.vdot(y, dA @ x) / np.vdot(y, x), rel=1e-10)


def test_speed_sweep_takes_newton_steps(monkeypatch):
    """On the speed-affine Table 4-3 wing the exact ``dA/dU`` gives Newton
    steps: two state matrices in the bracket (regula falsi start, one step)."""
    built = []
    matrices, first_chunk = fl._Sweep.matrices, fl._Sweep.matrices_and_first_basis

    def recording(self, values):
        built.extend(values)
        return matrices(self, values)

    def recording_first(self, values):      # the grid's first chunk
        built.extend(values)
        return first_chunk(self, values)
    case = twbgen.load_case(example_path("table_4_3_cas_m75"))
    sweep = fl._Sweep(case, "speed", "modal", None)
    U = 108.0
    A = sweep.matrices([U])[0]
    h = 1e-3
    fd = (sweep.matrices([U + h])[0] - sweep.matrices([U - h])[0]) / (2 * h)
    bracket = fl._Bracket.__new__(fl._Bracket)
    bracket.sweep = sweep
    assert np.allclose(bracket.state_derivative(U), fd, rtol=1e-6, atol=1e-9 * np.abs(A).max())
    monkeypatch.setattr(fl._Sweep, "matrices", recording)
    monkeypatch.setattr(fl._Sweep, "matrices_and_first_basis", recording_first)
    result = fl.flutter(case, "speed", (20.0, 150.0), 53)
    inside = [v for v in built[53:] if 20.0 < v < 150.0]
    assert len(inside) == 2 and result.critical == inside[-1]
