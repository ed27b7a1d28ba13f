"""The flutter sweep's eigen-solver (:func:`twbgen.flutter._geev`): LAPACK's
``dgeev`` called per matrix through SciPy, with numpy's workspace and numpy's
combination of a complex pair's columns, so the eigenvalues and vectors of
``numpy.linalg.eig`` and ``eigvals``; its failures name the point and say why."""
import importlib

import numpy as np
import pytest

import twbgen
from twbgen.case import example_path
from twbgen.errors import NumericalError

fl = importlib.import_module("twbgen.flutter")


def _agree(ours, theirs):
    """Equal, or (SciPy's and numpy's own OpenBLAS builds of differing
    versions) within a few ulp of the largest entry."""
    return np.array_equal(ours, theirs) or np.abs(ours - theirs).max() <= 1e-13 * np.abs(theirs).max()


@pytest.mark.parametrize("name, vary, rng, points", [
    ("nrel5mw_flutter", "omega", (1.5, 3.5), 11),
    ("table_4_3_cas_m75", "speed", (20.0, 150.0), 9),
])
def test_eigenpairs_are_numpys(name, vary, rng, points):
    """On the state matrices of a sweep (complex pairs and real lag roots,
    28 and 40 states): numpy's eigenvalues and unit eigenvectors, in its
    order; the eigenvalues alone are ``eigvals``'."""
    sweep = fl._Sweep(twbgen.load_case(example_path(name)), vary, "modal", None)
    values = np.linspace(*rng, points)
    A = sweep.matrices(values)
    lam, vec = sweep.solve(A, values)
    ref_lam, ref_vec = np.linalg.eig(A)
    assert lam.dtype == vec.dtype == complex
    assert (ref_lam.imag != 0).any() and (ref_lam.imag == 0).any()
    assert _agree(lam, ref_lam) and _agree(vec, ref_vec)
    spectrum = sweep.spectrum(A[3], values[3])
    assert _agree(spectrum, np.linalg.eigvals(A[3]).astype(complex))


def test_pairs_and_real_roots_on_random_matrices():
    """Stacks of every kind: all roots real (a symmetric matrix), pairs only
    (a rotation), mixed; each ``A v = lambda v`` with unit ``v``, pairs'
    vectors conjugate, as numpy returns them."""
    rng = np.random.default_rng(12)
    sym = rng.standard_normal((6, 6))
    stack = np.stack([sym + sym.T, np.kron(np.eye(3), [[0.0, -2.0], [2.0, 0.0]]),
                      rng.standard_normal((6, 6)), rng.standard_normal((6, 6))])
    lam, vec, failed = fl._geev(stack)
    assert failed is None
    ref_lam, ref_vec = np.linalg.eig(stack)
    assert _agree(lam, ref_lam) and _agree(vec, ref_vec)
    residual = np.matmul(stack, vec) - vec * lam[:, None, :]
    assert np.abs(residual).max() <= 1e-12 * np.abs(stack).max()
    assert np.allclose(np.linalg.norm(vec, axis=1), 1.0, atol=1e-14)
    assert (lam[0].imag == 0).all() and (lam[1].imag != 0).all()
    spectrum, none, failed = fl._geev(stack, vectors=False)
    assert none is None and failed is None and _agree(spectrum, ref_lam)


def test_a_matrix_with_nan_names_its_point():
    sweep = fl._Sweep(twbgen.load_case(example_path("table_4_3_cas_m75")), "speed", "modal", None)
    values = np.array([30.0, 40.0, 50.0])
    A = sweep.matrices(values)
    A[1, 3, 2] = np.nan
    with pytest.raises(NumericalError, match=r"eigen-solver failed at speed = 40: the state matrix contains NaN"):
        sweep.solve(A, values)
    assert sweep.spectrum(A[1], 40.0) is None        # the refinement then takes solve(), which says so


def test_no_convergence_names_its_point_and_lapacks_info(monkeypatch):
    """``geev``'s ``info > 0`` (the QR algorithm's failure, which numpy calls
    "Eigenvalues did not converge"): the point and LAPACK's info, nothing
    returned."""
    sweep = fl._Sweep(twbgen.load_case(example_path("table_4_3_cas_m75")), "speed", "modal", None)
    values = np.array([30.0, 40.0, 50.0])
    A = sweep.matrices(values)
    calls = []
    real = fl._dgeev

    def failing_third(a, **kwargs):
        calls.append(1)
        wr, wi, vl, vr, info = real(a, **kwargs)
        return wr, wi, vl, vr, (7 if len(calls) == 3 else info)
    monkeypatch.setattr(fl, "_dgeev", failing_third)
    with pytest.raises(NumericalError, match=r"at speed = 50: the QR algorithm did not converge "
                                             r"\(LAPACK geev info = 7\)"):
        sweep.solve(A, values)


def test_workspace_is_numpys_query():
    """The optimal workspace of geev's query itself, as numpy sizes it (the
    blocking, and so the numbers, of ``numpy.linalg.eig``; above LAPACK's
    minimum, 4n with vectors), kept per order and kind."""
    from scipy.linalg.lapack import dgeev_lwork
    fl._GEEV_WORK.clear()
    for n in (6, 40, 140):
        query = int(dgeev_lwork(n, compute_vl=0)[0])
        assert query > 4 * n and fl._geev_work(n, True) == query
        assert fl._geev_work(n, False) == int(dgeev_lwork(n, compute_vl=0, compute_vr=0)[0])
    assert set(fl._GEEV_WORK) == {(n, v) for n in (6, 40, 140) for v in (True, False)}


def test_complex_matrices_are_refused():
    """``dgeev`` would cast a complex matrix to real, dropping its imaginary
    part with only a warning: refused instead."""
    with pytest.raises(TypeError, match="real matrices only"):
        fl._geev(np.eye(3, dtype=complex)[None])
