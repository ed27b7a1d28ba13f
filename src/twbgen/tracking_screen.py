"""The single-precision screen of a flutter sweep's tracking in one compiled
pass (:func:`twbgen.flutter._screened_assignments` states the rule and its
margin).

Per step and row it finds the column of largest ``|prod|^2`` (the least
bound of the cost ``1 - MAC + distance``), that column's screened cost and
how many columns come within it; the vectorised form of the same rule took
about a dozen passes over the ``[step, row, column]`` products, each a
temporary of their size, twice this pass's time on the NREL 5-MW grid.  The
arithmetic is the vectorised form's, operation for operation and in the
same precisions (float32 squares and sums, their bound's ``1 - |prod|^2`` in
float32, the distance term and the sum in double), so the decisions are its
bit for bit (``tests/test_flutter_permutations.py``).
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def screened_columns(prod32, prev_lam, lam, weight, margin):
    """``best[step, row]``: the column of largest ``|prod32[step, row, :]|^2``
    (the first of equal ones) for the steps the screen decides, ``-1`` rows
    for the others.  A step is decided where its rows' columns are distinct
    and each row has no other column with ``|prod|^2 >= 1 - cost`` (float32),
    ``cost = |prev_lam - lam[best]| weight[step] + (1 - |prod|^2[best]) +
    margin``."""
    steps, n = prod32.shape[0], prod32.shape[1]
    best = np.empty((steps, n), dtype=np.intp)
    squares = np.empty(n, dtype=np.float32)
    taken = np.empty(n, dtype=np.bool_)
    one = np.float32(1.0)
    for s in range(steps):
        decided = True
        taken[:] = False
        for r in range(n):
            column = 0
            largest = np.float32(-1.0)
            for c in range(n):
                z = prod32[s, r, c]
                square = z.real * z.real + z.imag * z.imag
                squares[c] = square
                if square > largest:
                    largest = square
                    column = c
            best[s, r] = column
            if taken[column]:
                decided = False
            taken[column] = True
            dr = prev_lam[s, r].real - lam[s, column].real
            di = prev_lam[s, r].imag - lam[s, column].imag
            cost = math.sqrt(dr * dr + di * di) * weight[s]
            cost += np.float64(one - largest)
            cost += margin
            threshold = np.float32(1.0 - cost)
            near = 0
            for c in range(n):
                if squares[c] >= threshold:
                    near += 1
            if near != 1:
                decided = False
        if not decided:
            best[s, :] = -1
    return best
