"""Symmetric eigen-decomposition of a stack of small matrices in one compiled loop.

A rotor-speed sweep solves the modal problem of the blade at every grid point:
for the NREL 5-MW blade 82 symmetric 12 x 12 blocks per 41-point sweep
(:class:`twbgen.prepared._FieldBlocks`).  At that size LAPACK's ``dsyevd``
(``numpy.linalg.eigh``) spends most of its time outside arithmetic (argument
checks, workspace queries, several routine calls per plane rotation): about
11 us a block, against 3.8 us here, where the same decomposition is done
with the classical algorithms in one Numba loop over the stack:

* Householder reduction to tridiagonal form, the transformations accumulated
  (the Algol procedure ``tred2`` of Wilkinson and Reinsch's Handbook for
  Automatic Computation, vol. II, 1971, as EISPACK and JAMA have it);
* the implicit QL algorithm with shifts on the tridiagonal matrix, the
  rotations applied to the accumulated transformation (``tql2``, ibid.);
* the eigenpairs sorted ascending, as ``eigh`` returns them.

Both steps are backward stable, as LAPACK's are, so the eigenvalues agree
with ``eigh``'s to a few ulp of the matrix norm (on the NREL blade, 18 to
5e6, the lowest to ~1e-11 relative) and the eigenvectors of simple
eigenvalues to round-off up to sign; within a repeated eigenvalue either
returns some orthonormal basis of its eigenspace.  Only the lower triangle
is read (as ``eigh`` reads it).  Matrices larger than ``MAX_ORDER`` go to
LAPACK, whose blocked reduction catches up as the order grows; so do stacks
with entries beyond 1e100 or below 1e-100, because the QL's plane rotations
take ``sqrt(a^2 + b^2)`` (not ``hypot``, a quarter of the time), which
could overflow or underflow there.
"""
from __future__ import annotations

import math

import numba
import numpy as np

#: Largest order solved here (on random stacks the compiled loop takes 0.47x
#: LAPACK's time at order 6-12, 0.56x at 32 and 0.78x at 64, its unblocked
#: O(n^3) loops losing ground to LAPACK's blocked reduction as n grows);
#: above it ``numpy.linalg.eigh``.
MAX_ORDER = 32
#: QL iterations allowed per eigenvalue (EISPACK's limit); more means the
#: input was not finite.
MAX_ITERATIONS = 30
_EPS = 2.0 ** -52


@numba.njit(cache=True, error_model="numpy")
def _householder_ql(stack, values, vectors):
    """``values[p]`` ascending and ``vectors[p]`` (columns) of each
    symmetric ``stack[p]`` (its lower triangle); the index of the first
    matrix whose QL iteration does not converge, else -1.

    The transformation is kept transposed (``Z = V^T``), so that the
    rotations of the QL sweep and the Householder updates run along
    contiguous rows."""
    n = stack.shape[1]
    d = np.empty(n)
    e = np.empty(n)
    Z = np.empty((n, n))
    for p in range(stack.shape[0]):
        for i in range(n):
            for j in range(i + 1):
                Z[j, i] = stack[p, i, j]            # V[i, j], from the lower triangle
                Z[i, j] = stack[p, i, j]
        # -- tred2: Householder reduction to tridiagonal form (d, e) ------------
        for j in range(n):
            d[j] = Z[j, n - 1]
        for i in range(n - 1, 0, -1):
            scale = 0.0
            h = 0.0
            for k in range(i):
                scale += abs(d[k])
            if scale == 0.0:
                e[i] = d[i - 1]
                for j in range(i):
                    d[j] = Z[j, i - 1]
                    Z[j, i] = 0.0
                    Z[i, j] = 0.0
            else:
                for k in range(i):
                    d[k] /= scale
                    h += d[k] * d[k]
                f = d[i - 1]
                g = math.sqrt(h)
                if f > 0.0:
                    g = -g
                e[i] = scale * g
                h -= f * g
                d[i - 1] = f - g
                for j in range(i):
                    e[j] = 0.0
                for j in range(i):
                    f = d[j]
                    Z[i, j] = f
                    g = e[j] + Z[j, j] * f
                    for k in range(j + 1, i):
                        g += Z[j, k] * d[k]
                        e[k] += Z[j, k] * f
                    e[j] = g
                f = 0.0
                for j in range(i):
                    e[j] /= h
                    f += e[j] * d[j]
                hh = f / (h + h)
                for j in range(i):
                    e[j] -= hh * d[j]
                for j in range(i):
                    f = d[j]
                    g = e[j]
                    for k in range(j, i):
                        Z[j, k] -= f * e[k] + g * d[k]
                    d[j] = Z[j, i - 1]
                    Z[j, i] = 0.0
            d[i] = h
        # the accumulated transformations
        for i in range(n - 1):
            Z[i, n - 1] = Z[i, i]
            Z[i, i] = 1.0
            h = d[i + 1]
            if h != 0.0:
                for k in range(i + 1):
                    d[k] = Z[i + 1, k] / h
                for j in range(i + 1):
                    g = 0.0
                    for k in range(i + 1):
                        g += Z[i + 1, k] * Z[j, k]
                    for k in range(i + 1):
                        Z[j, k] -= g * d[k]
            for k in range(i + 1):
                Z[i + 1, k] = 0.0
        for j in range(n):
            d[j] = Z[j, n - 1]
            Z[j, n - 1] = 0.0
        Z[n - 1, n - 1] = 1.0
        e[0] = 0.0
        # -- tql2: implicit QL with shifts on (d, e), rotations into Z ------------
        for i in range(1, n):
            e[i - 1] = e[i]
        e[n - 1] = 0.0
        f = 0.0
        tst1 = 0.0
        for l in range(n):
            tst1 = max(tst1, abs(d[l]) + abs(e[l]))
            m = l
            while m < n - 1 and abs(e[m]) > _EPS * tst1:
                m += 1
            iterations = 0
            while m > l:
                iterations += 1
                if iterations > MAX_ITERATIONS:
                    return p
                g = d[l]
                q = (d[l + 1] - g) / (2.0 * e[l])
                # sqrt(q^2 + 1), not hypot (a library call, a quarter of the
                # time); |q| >= 1e150 would overflow q^2, and sqrt(q^2 + 1) = |q| there
                r = math.sqrt(q * q + 1.0) if abs(q) < 1e150 else abs(q)
                if q < 0.0:
                    r = -r
                d[l] = e[l] / (q + r)
                d[l + 1] = e[l] * (q + r)
                dl1 = d[l + 1]
                h = g - d[l]
                for i in range(l + 2, n):
                    d[i] -= h
                f += h
                q = d[m]
                c = 1.0
                c2 = 1.0
                c3 = 1.0
                el1 = e[l + 1]
                s = 0.0
                s2 = 0.0
                for i in range(m - 1, l - 1, -1):
                    c3 = c2
                    c2 = c
                    s2 = s
                    g = c * e[i]
                    h = c * q
                    # the entries are below 1e100 (eigh's check), so q^2 + e^2
                    # cannot overflow; where it underflows, hypot
                    r2 = q * q + e[i] * e[i]
                    r = math.sqrt(r2) if r2 > 1e-290 else math.hypot(q, e[i])
                    e[i + 1] = s * r
                    inverse = 1.0 / r
                    s = e[i] * inverse
                    c = q * inverse
                    q = c * d[i] - s * g
                    d[i + 1] = h + s * (c * g + s * d[i])
                    for k in range(n):
                        h = Z[i + 1, k]
                        Z[i + 1, k] = s * Z[i, k] + c * h
                        Z[i, k] = c * Z[i, k] - s * h
                q = -s * s2 * c3 * el1 * e[l] / dl1
                e[l] = s * q
                d[l] = c * q
                if not abs(e[l]) > _EPS * tst1:
                    break
            d[l] += f
            e[l] = 0.0
        # ascending, vectors along
        for i in range(n - 1):
            k = i
            low = d[i]
            for j in range(i + 1, n):
                if d[j] < low:
                    k = j
                    low = d[j]
            if k != i:
                d[k] = d[i]
                d[i] = low
                for j in range(n):
                    t = Z[i, j]
                    Z[i, j] = Z[k, j]
                    Z[k, j] = t
        for i in range(n):
            values[p, i] = d[i]
            for j in range(n):
                vectors[p, i, j] = Z[j, i]
    return -1


def eigh(stack):
    """``(w[..., n], V[..., n, n])`` of the symmetric matrices ``stack[..., n, n]``,
    as ``numpy.linalg.eigh`` returns them (ascending; ``V[..., :, k]`` the unit
    eigenvector of ``w[..., k]``; the lower triangle read): compiled QL for
    ``n <= MAX_ORDER`` and entries of magnitude 1e-100 to 1e100 (or zero),
    ``numpy.linalg.eigh`` otherwise.  Raises
    ``numpy.linalg.LinAlgError`` for a matrix with NaN or inf entries, or where
    the iteration does not converge."""
    stack = np.asarray(stack, dtype=float)
    shape, n = stack.shape, stack.shape[-1]
    if n > MAX_ORDER or n == 0 or stack.size == 0:
        return np.linalg.eigh(stack)
    flat = np.ascontiguousarray(stack.reshape(-1, n, n))
    largest = np.abs(flat).max()
    if not np.isfinite(largest):
        raise np.linalg.LinAlgError("Eigenvalues did not converge (the matrix has NaN or inf entries)")
    if largest > 1e100 or 0.0 < largest < 1e-100:
        return np.linalg.eigh(stack)          # the QL's squares could overflow or underflow
    values, vectors = np.empty(flat.shape[:2]), np.empty(flat.shape)
    failed = _householder_ql(flat, values, vectors)
    if failed >= 0:
        raise np.linalg.LinAlgError(f"Eigenvalues did not converge (matrix {failed} of the stack)")
    return values.reshape(shape[:-1]), vectors.reshape(shape)
