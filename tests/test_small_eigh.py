"""``twbgen.small_eigh.eigh``, the compiled symmetric eigen-solve of the
rotating blades' modal blocks, against LAPACK's (``numpy.linalg.eigh``) and
against the definition: ``C V = V diag(w)``, ``V^T V = I``, ``w`` ascending."""
import numpy as np
import pytest

from twbgen import small_eigh

EPS = np.finfo(float).eps


def _check(C, w, V, tol=32):
    """Eigen-decomposition of the symmetric ``C`` (stack) to ``tol`` ulp of its norm."""
    n = C.shape[-1]
    reference = np.linalg.eigvalsh(C)
    norm = np.abs(reference).max(axis=-1, keepdims=True)
    norm = np.where(norm > 0.0, norm, 1.0)
    assert np.all(np.abs(w - reference) <= tol * n * EPS * norm)
    residual = np.linalg.norm(C @ V - V * w[..., None, :], axis=(-2, -1))
    assert np.all(residual <= tol * n * EPS * norm[..., 0])
    assert np.abs(np.swapaxes(V, -1, -2) @ V - np.eye(n)).max() <= tol * n * EPS
    assert np.all(np.diff(w, axis=-1) >= 0.0)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 12, 13, 24, 32])
def test_random_symmetric_stacks(n):
    rng = np.random.default_rng(n)
    X = rng.standard_normal((3, 7, n, n))
    C = X + np.swapaxes(X, -1, -2)
    w, V = small_eigh.eigh(C)
    assert w.shape == (3, 7, n) and V.shape == (3, 7, n, n)
    _check(C, w, V)


def test_graded_repeated_and_zero_matrices():
    """A spread of 1e8 (the NREL blade's modal blocks span 18 to 5e6),
    exactly repeated eigenvalues (the eigenspace's basis orthonormal),
    a diagonal and a zero matrix."""
    rng = np.random.default_rng(3)
    Q = np.linalg.qr(rng.standard_normal((12, 12)))[0]
    graded = Q @ np.diag(10.0 ** np.linspace(0.0, 8.0, 12)) @ Q.T
    repeated = Q @ np.diag(np.repeat([1.0, 2.0, 5.0], 4)) @ Q.T
    diagonal = np.diag(np.arange(12.0)[::-1])
    C = np.stack([0.5 * (A + A.T) for A in (graded, repeated, diagonal, np.zeros((12, 12)))])
    w, V = small_eigh.eigh(C)
    _check(C, w, V)
    assert np.array_equal(w[2], np.arange(12.0))
    assert np.array_equal(w[3], np.zeros(12)) and np.array_equal(V[3], np.eye(12))
    # the modes of simple eigenvalues are LAPACK's up to sign
    w0, V0 = np.linalg.eigh(C[0])
    sign = np.sign(np.sum(V[0] * V0, axis=0))
    np.testing.assert_allclose(V[0] * sign, V0, atol=1e-12)


def test_reads_the_lower_triangle():
    """As ``numpy.linalg.eigh``: the strict upper triangle is not read."""
    rng = np.random.default_rng(5)
    X = rng.standard_normal((4, 9, 9))
    C = X + np.swapaxes(X, -1, -2)
    garbage = np.tril(C) + np.triu(rng.standard_normal(C.shape), 1)
    w, V = small_eigh.eigh(garbage)
    w1, V1 = small_eigh.eigh(C)
    assert np.array_equal(w, w1) and np.array_equal(V, V1)


def test_bad_input_and_large_orders():
    """NaN or inf entries raise LAPACK's error type; above ``MAX_ORDER``, or
    with entries beyond 1e100 or below 1e-100, the solve is numpy's."""
    C = np.eye(6)[None].repeat(3, axis=0)
    C[1, 2, 1] = np.nan
    with pytest.raises(np.linalg.LinAlgError, match="NaN or inf"):
        small_eigh.eigh(C)
    C[1, 2, 1] = np.inf
    with pytest.raises(np.linalg.LinAlgError):
        small_eigh.eigh(C)
    rng = np.random.default_rng(11)
    for n, scale in ((small_eigh.MAX_ORDER + 1, 1.0), (6, 1e120), (6, 1e-120)):
        X = rng.standard_normal((2, n, n))
        C = scale * (X + np.swapaxes(X, -1, -2))
        w, V = small_eigh.eigh(C)
        w0, V0 = np.linalg.eigh(C)
        assert np.array_equal(w, w0) and np.array_equal(V, V0)


def test_wide_but_safe_scales():
    """Entries up to 1e100 and down to 1e-100 stay in the compiled QL (its
    squares do not overflow or underflow there)."""
    rng = np.random.default_rng(13)
    for scale in (1e95, 1e-95):
        X = rng.standard_normal((3, 8, 8))
        C = scale * (X + np.swapaxes(X, -1, -2))
        w, V = small_eigh.eigh(C)
        _check(C, w, V)


def test_fixed_wing_flutter_does_not_load_numba():
    """Numba (~0.4 s to import, and its compile on an empty cache) is loaded
    only where a rotating blade's modal blocks are solved: the demo's
    fixed-wing sweep (``make demo``, the cold-start measure) runs without it."""
    import os
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    code = ("import sys, twbgen\n"
            "from twbgen.case import example_path\n"
            "twbgen.flutter(twbgen.load_case(example_path('table_4_3_cas_m75')), vary='speed', "
            "range=(20.0, 150.0), points=9)\n"
            "assert 'numba' not in sys.modules, 'numba loaded'\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join([str(root / "src"), str(root)])})
    assert out.returncode == 0, out.stderr
