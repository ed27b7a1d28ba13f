"""Linear flutter and divergence sweeps (thesis 4.2.2.2, 4.3, 4.4.3.2, 5.2.6.1).

Along the swept parameter P (``speed``, ``mach``, ``omega`` or ``inflow``) the
eigenvalues of the aeroelastic state matrix are computed on a grid and
tracked from point to point by eigenvector correlation (MAC assignment, not
frequency sorting: modes cross); the grid is solved in stacked eigen-
decompositions and its tracking decided in batches (:func:`_screened_assignments`),
with :func:`track` deciding every step that is not certain there, so the
branches are those of point-by-point tracking.  Where a complex pair turns
into two real roots (or two real roots into a pair, or a pair into a real
root and a member of another pair) an assignment and its complex conjugate
cost exactly the same; :func:`_conjugate_ties` decides those ties one way
(the member with ``Im > 0`` and the larger real root continue each other),
so round-off of the matrices does not.  The first grid interval in which a tracked
branch's growth rate ``Re(lambda)`` changes sign brackets the critical point,
which is refined on that branch (:func:`_refine`): Newton steps (exact
``dA/dP``: the speed-affine split) or inverse quadratic interpolation on its
growth rate, to 1e-8 relative, its eigenvalue at each point by inverse
iteration and Newton's method on the bordered eigen-system
``(A - lambda I) x = 0``, ``c^H x = 1`` instead of a full eigen-decomposition,
checked by one full eigen-decomposition at the point accepted; Brent's method
(1e-6 relative, a full eigen-decomposition per step) where that fails.  Zero
frequency there is divergence, non-zero flutter; the branch is labelled with
the structural mode it grew from (``1F``, ``1T``, ...).
"""
from __future__ import annotations

import builtins
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.linalg.lapack import dgeev as _dgeev, dgeev_lwork as _dgeev_lwork, zgesv as _zgesv
from scipy.optimize import brentq, linear_sum_assignment

from twbgen import progress as _progress
from twbgen.aeroelastic import is_rotating, structural_modes
from twbgen.case import VARY_KEYS
from twbgen.errors import CaseError, NumericalError
from twbgen.modal import energy_fractions, label_modes
from twbgen.structure import structural_model

# Eigenvalues with |Im| below this fraction of the first structural frequency
# count as real (divergence, lag states).
REAL_TOL = 1e-3
# A branch is unstable when Re(lambda) exceeds this fraction of |lambda|:
# structural modes the air does not touch (chordwise bending) are neutral, and
# their Re(lambda) is round-off that must not read as flutter.
GROWTH_TOL = 1e-7


@dataclass
class FlutterResult:
    instability: str
    vary: str
    critical: float | None
    frequency_hz: float | None
    frequency_rad_s: float | None
    mode: str | None
    values: list
    branch_labels: list
    frequencies_hz: list = field(repr=False)       # [point][branch]
    growth_rates: list = field(repr=False)         # [point][branch] Re(lambda), 1/s
    damping: list = field(repr=False)              # [point][branch] -Re/|lambda|
    route: str = "modal"
    title: str = ""
    unstable_at_start: bool = False   # already unstable at the lower end of the range
    switch: str = "follow"            # mixed model: regions follow the operating point, or fixed
    switch_point_m: float | None = None   # mixed model at the critical point: inboard end of the compressible span

    def to_json_dict(self):
        return {"instability": self.instability, "vary": self.vary, "critical": self.critical,
                "frequency_hz": self.frequency_hz, "frequency_rad_s": self.frequency_rad_s,
                "mode": self.mode, "route": self.route, "unstable_at_start": self.unstable_at_start,
                "switch": self.switch, "switch_point_m": self.switch_point_m,
                "values": self.values,
                "branch_labels": self.branch_labels, "frequencies_hz": self.frequencies_hz,
                "growth_rates": self.growth_rates, "damping": self.damping}

    def format_table(self):
        unit = {"speed": "m/s", "mach": "", "omega": "rad/s", "inflow": "m/s"}[self.vary]
        lines = [self.title]
        if self.unstable_at_start:
            lines.append(f"{self.instability} already at the lower end {self.vary} = {self.values[0]:g} {unit} "
                         f"(branch {self.mode}): the critical point lies below the range; lower LO")
        elif self.instability == "none":
            lines.append(f"no instability for {self.vary} in [{self.values[0]:g}, {self.values[-1]:g}] {unit}")
        else:
            lines.append(f"{self.instability} at {self.vary} = {self.critical:.6g} {unit}"
                         f"  (frequency {self.frequency_hz:.4g} Hz = {self.frequency_rad_s:.4g} rad/s,"
                         f" branch {self.mode})")
        lines.append(f"route: {self.route}; branches tracked: {', '.join(self.branch_labels)}")
        return "\n".join(lines)

    def plot(self, path):
        from twbgen.plotting import plot_flutter
        plot_flutter(self, path)

    def to_xarray(self):
        """The tracked branches along the parameter as an xarray Dataset
        (dimensions ``vary`` x ``branch``; the critical point in attrs)."""
        import xarray as xr
        unit = {"speed": "m/s", "mach": "1", "omega": "rad/s", "inflow": "m/s"}[self.vary]
        dims = (self.vary, "branch")
        attrs = {k: ("" if v is None else v) for k, v in self.to_json_dict().items()
                 if not isinstance(v, list)}
        return xr.Dataset(
            {"frequency_hz": (dims, np.asarray(self.frequencies_hz, float), {"units": "Hz"}),
             "growth_rate": (dims, np.asarray(self.growth_rates, float), {"units": "1/s"}),
             "damping": (dims, np.asarray(self.damping, float), {"units": "1", "long_name": "-Re/|lambda|"})},
            coords={self.vary: (self.vary, np.asarray(self.values, float), {"units": unit}),
                    "branch": ("branch", list(self.branch_labels))},
            attrs={"title": self.title, **attrs})


def set_parameter(case, vary, value):
    return case.with_overrides({VARY_KEYS[vary]: float(value)})


def check_vary(case, vary, lo, hi):
    if vary not in VARY_KEYS:
        raise CaseError(f"--vary: must be one of {', '.join(VARY_KEYS)}, got {vary!r}")
    if not lo < hi:
        raise CaseError(f"--range: LO must be < HI, got {lo:g} {hi:g}")
    if case.aero.model == "none":
        raise CaseError("aero.model: 'none' has no aerodynamic loads; a flutter sweep needs "
                        "'wagner', 'indicial' or 'mixed'")
    from twbgen.analyses.base import check_vary_kind
    check_vary_kind(case, vary)   # one definition of which parameter fits which case
    if vary == "mach" and not (0.0 <= lo and hi < 1.0):
        raise CaseError("--range: Mach numbers must lie in [0, 1)")
    if lo < 0.0:
        raise CaseError(f"--range: {vary} must be >= 0, got {lo:g}")
    from twbgen.aero.validity import check_indicial_mach
    check_indicial_mach(case, vary, hi, lo)


# Grid points whose eigen-decompositions are computed together
# (:func:`_geev` on an array of matrices): at most this many
# matrix entries per chunk, so that the eigenvectors of a chunk stay in cache.
CHUNK_ENTRIES = 250_000
# Batched tracking decides a step only where each row's cheapest column beats
# the next by more than this (costs are O(1); their round-off ~1e-16).
TIE_MARGIN = 1e-12


class _Sweep:
    """Evaluates the system along P on a model prepared once
    (:class:`twbgen.prepared.AeroelasticModel`: structure, strips, modal
    basis and, for a fixed wing with Wagner strips, the speed-affine split)."""

    def __init__(self, case, vary, route, modes, compressible=None):
        from twbgen.prepared import AeroelasticModel
        self.case, self.vary, self.route, self.modes = case, vary, route, modes
        self.compressible = compressible
        self.model = AeroelasticModel(case, vary, route, modes, compressible)
        self.rotating = self.model.rotating
        self.struct = self.model.fixed
        if vary == "omega":
            self.at_rest, self.spun = self.model.at_rest, self.model.spun
        self.shapes = self.model.shapes

    def struct_z(self):
        return self.model.z

    def structure_at(self, value):
        return self.model.structure_at(self.model.point(value)["omega"])

    def solve(self, A, values):
        """Eigenvalues ``[point, k]`` and unit eigenvectors ``[point, :, k]``
        of the state matrices ``A[point]`` (:func:`_geev`: LAPACK's ``geev``,
        the routine and the numbers of ``numpy.linalg.eig``)."""
        lam, vec, failed = _geev(A, vectors=True)
        if failed is not None:
            point, reason = failed
            raise NumericalError(f"eigen-solver failed at {self.vary} = {values[point]:g}: {reason}")
        return lam, vec

    def spectrum(self, A, value):
        """The eigenvalues of one state matrix ``A`` (at ``vary = value``)
        without its eigenvectors (``geev`` without vectors: about two thirds
        of the time); ``None`` where the solver fails or they are not finite
        (the caller then takes :meth:`solve`, which says so)."""
        lam, _, failed = _geev(A[None], vectors=False)
        return None if failed is not None else lam[0]

    def matrices(self, values):
        """State matrices ``[point, :, :]`` at ``vary = values``."""
        return self.model.state_matrices(values)

    def matrices_and_first_basis(self, values):
        """:meth:`matrices` and the route's basis at ``values[0]`` from the
        same evaluation (:meth:`AeroelasticModel.states_and_first_basis`)."""
        return self.model.states_and_first_basis(values)

    def eig(self, value):
        system = self.model.system(value)
        lam, vec = self.solve(system.A[None], [value])
        return lam[0], vec[0], system

    def eigenpairs(self, value):
        """Eigenvalues and unit eigenvectors at ``vary = value`` (the state
        matrix of :meth:`matrices`, without the system around it)."""
        lam, vec = self.solve(self.matrices([value]), [value])
        return lam[0], vec[0]


# ``geev``'s optimal workspace per (order, vectors), from its workspace query
# (as ``numpy.linalg.eig`` sizes it: the same blocking, the same numbers)
_GEEV_WORK = {}


def _geev_work(n, vectors):
    work = _GEEV_WORK.get((n, vectors))
    if work is None:
        query, info = _dgeev_lwork(n, compute_vl=0, compute_vr=int(vectors))
        work = _GEEV_WORK[n, vectors] = max(int(query), 4 * n, 1) if info == 0 else max(4 * n, 1)
    return work


def _geev(A, vectors=True):
    """``(lam[point, k], vec[point, :, k], failed)``: the eigenvalues and,
    with ``vectors``, the unit right eigenvectors of each real matrix
    ``A[point]``, by LAPACK's ``dgeev`` called once per matrix through
    SciPy, with the workspace ``numpy.linalg.eig`` queries: the routine of
    ``numpy.linalg.eig`` and ``eigvals``, and their numbers (to the bit
    here; SciPy and numpy each bring their own OpenBLAS build, so to
    round-off where those differ), without numpy's handling around each
    call (about 0.6 ms of the 41-point NREL 5-MW grid's 11 ms; nothing on
    the Table 4-3 grid's 28-state matrices, where numpy's stacked call
    was as fast).  LAPACK returns a complex pair as two real columns,
    ``Re`` and ``Im`` of the member with ``Im > 0``; they are combined here
    as numpy does.  Always complex (``vec`` ``None`` without vectors).
    ``failed``: ``(point, reason)`` of the first matrix that has NaN or inf
    entries, on which ``geev`` did not converge or whose eigenvalues are
    not finite (``lam`` and ``vec`` are then ``None``), else ``None``."""
    if A.dtype.kind != "f":      # dgeev would drop an imaginary part without an error
        raise TypeError(f"_geev: real matrices only, got {A.dtype}")
    k, n = A.shape[0], A.shape[1]
    work = _geev_work(n, vectors)
    # one copy of the stack, each matrix in Fortran order, which geev then
    # overwrites in place (instead of a copy inside every call)
    columns = np.ascontiguousarray(A.transpose(0, 2, 1)).transpose(0, 2, 1)
    wr, wi = np.empty((k, n)), np.empty((k, n))
    vr = np.empty((k, n, n)) if vectors else None
    for p in builtins.range(k):
        re, im, _, v, info = _dgeev(columns[p], compute_vl=0, compute_vr=int(vectors), lwork=work, overwrite_a=1)
        if info != 0:
            return None, None, (p, _geev_failure(A[p], info))
        wr[p], wi[p] = re, im
        if vectors:
            vr[p] = v
    lam = np.empty((k, n), dtype=complex)
    lam.real, lam.imag = wr, wi
    finite = np.isfinite(lam).all(axis=1)
    if not finite.all():
        p = int(np.argmin(finite))
        return None, None, (p, _geev_failure(A[p], 0))
    if not vectors:
        return lam, None, None
    vec = vr.astype(complex)
    point, col = np.nonzero(wi > 0.0)           # the first member of each pair
    real, imag = vr[point, :, col], vr[point, :, col + 1]
    vec[point, :, col] = real + 1j * imag
    vec[point, :, col + 1] = real - 1j * imag
    # LAPACK's vectors have unit norm to a few ulp (dgeev normalises each;
    # a pair's are its columns): not normalised again
    return lam, vec, None


def _geev_failure(a, info):
    """Why :func:`_geev` failed on the matrix ``a`` (``info``: geev's)."""
    if not np.isfinite(a).all():
        return "the state matrix contains NaN or inf"
    if info > 0:
        return f"the QR algorithm did not converge (LAPACK geev info = {info})"
    if info < 0:
        return f"LAPACK geev rejected argument {-info}"
    return "non-finite eigenvalues"


class _Coordinates(NamedTuple):
    """What :func:`structural_branches` needs of a system: the route's basis
    and the number of structural unknowns of the state."""
    basis: np.ndarray
    n_struct: int


_TINY = np.finfo(float).tiny


def _mac(a, b, prod=None):
    """|a^H b|^2 / (|a|^2 |b|^2) for all column pairs (``prod``: ``a^H b`` if known).
    (``np.sum`` and ``np.outer``'s operations, without their Python wrappers.)"""
    num = np.abs(np.conj(a).T @ b if prod is None else prod) ** 2
    den = np.add.reduce(np.abs(a) ** 2, 0)[:, None] * np.add.reduce(np.abs(b) ** 2, 0)[None, :]
    return num / np.maximum(den, _TINY)   # a zero vector correlates with nothing


def _step_products(lam0, vec0, lam, vec, dtype=complex):
    """``(prev_lam, prod)`` of the steps between consecutive points: step
    ``j`` goes from point ``j`` (``lam0, vec0`` for ``j = 0``, else
    ``lam[j - 1], vec[j - 1]``) to point ``j + 1`` (``lam[j], vec[j]``);
    ``prev_lam[j]`` are its first point's eigenvalues and ``prod[j] =
    prev_vec^H vec`` the products of its eigenvectors (one batched matrix
    product for all steps), in ``dtype`` (``complex64``: the screen of
    :func:`_screened_assignments`).  The previous points' vectors are
    conjugated after the cast to ``dtype`` (rounding commutes with the
    sign change: the same numbers, one cast of the vectors instead of
    two)."""
    steps = vec.shape[0]
    right = vec if vec.dtype == dtype else vec.astype(dtype)
    prev_vec = np.empty(vec.shape, dtype)    # conjugated eigenvectors of the previous points
    prev_lam = np.empty_like(lam)
    if steps:
        np.conjugate(vec0, out=prev_vec[0], casting="same_kind")
        np.conjugate(right[:-1], out=prev_vec[1:])
        prev_lam[0], prev_lam[1:] = lam0, lam[:-1]
    return prev_lam, np.matmul(prev_vec.transpose(0, 2, 1), right)


def _exact_products(prev_vec, vec):
    """``prev_vec^H vec`` of each step (``[step, :, :]``): the products of
    :func:`_step_products` for the steps given (the same stacked product,
    bit for bit)."""
    return np.matmul(np.conjugate(prev_vec).transpose(0, 2, 1), vec)


# The single-precision screen's margin per state (:func:`_screened_assignments`):
# a product of two unit vectors of n complex entries rounded to single
# precision and summed there is within ~2.8 n 2^-24 of the double one, |p|^2
# within twice that; 16 n 2^-24 covers the screened costs and the best
# one's on both sides with room.
SCREEN_MARGIN_PER_STATE = 16.0 * 2.0 ** -24


def _screened_assignments(prev_lam, lam, prod32):
    """The columns :func:`track` chooses, for the steps that a
    single-precision screen decides, ``-1`` rows for the others.

    ``prod32`` are the steps' eigenvector products in ``complex64``
    (:func:`_step_products`; half the cost of the double ones).  The
    eigenvectors are LAPACK's unit vectors, so a step's cost (``1 - MAC``
    plus ``0.1 |delta lambda| / max(1, |lambda|max)``, :func:`_track_cost`)
    is ``1 - |prod|^2`` plus the distance term to ~1e-15, and at least
    ``1 - |prod|^2`` (the distance term is not negative).  Per row, the
    column of least screened bound and its screened cost (the distance term
    in double precision); a step is decided where each row's column is
    distinct and every other column's bound exceeds that cost by more than
    ``SCREEN_MARGIN_PER_STATE * n + TIE_MARGIN``.  The screened numbers are
    within half that margin of the double ones, so the double costs of
    those steps have the same row minima, each farther than ``TIE_MARGIN``
    from the next: :func:`assignment` takes those (no collision) and
    :func:`_conjugate_ties` leaves them (the mirror of a certain choice is
    itself).  ``tests/test_flutter_permutations.py`` checks the screen
    against the double costs."""
    n = prod32.shape[1]
    # |prod|^2 = Re^2 + Im^2 (the bound is 1 - |prod|^2), the squares in one
    # contiguous product of the interleaved (Re, Im) pairs instead of two on
    # strided views
    squares = np.ascontiguousarray(prod32).view(np.float32)
    squares = np.multiply(squares, squares)
    mac = np.add(squares[..., 0::2], squares[..., 1::2])
    best = np.argmax(mac, axis=2)                                 # [step, row]: the least bound
    steps = np.arange(best.shape[0])[:, None]
    lam_best = lam[steps, best]
    dr, di = prev_lam.real - lam_best.real, prev_lam.imag - lam_best.imag
    cost_best = np.sqrt(dr * dr + di * di) * _distance_weight(prev_lam)[:, None]
    rows = best.size
    cost_best += 1.0 - mac.reshape(rows, n)[np.arange(rows), best.reshape(rows)].reshape(best.shape)  # bound at best
    cost_best += SCREEN_MARGIN_PER_STATE * n + TIE_MARGIN
    near = mac >= (1.0 - cost_best)[:, :, None].astype(np.float32)     # bound <= cost_best
    ok = near.sum(axis=(1, 2)) == near.shape[1]     # each row: its best alone
    ordered = np.sort(best, axis=1)
    ok &= (ordered[:, 1:] != ordered[:, :-1]).all(axis=1)
    best[~ok] = -1
    return best


def _distance_weight(prev_lam):
    """``0.1 / max(1, |lambda|max)`` of each step's first point."""
    return 0.1 / np.maximum(1.0, np.abs(prev_lam).max(axis=1, initial=0.0))


def _track_cost(prev_lam, prev_vec, lam, vec, prod=None):
    """Cost of continuing branch ``r`` by eigenvalue ``c``: ``1 - MAC`` plus
    ``0.1 |delta lambda| / max(1, |lambda|max)`` (:func:`_stacked_track_costs`
    of one step; ``prod = prev_vec^H vec`` if known)."""
    if prod is None:
        prod = np.conj(prev_vec).T @ vec
    return _stacked_track_costs(prev_lam[None], prev_vec[None], lam[None], vec[None], prod[None])[0]


def _stacked_track_costs(prev_lam, prev_vec, lam, vec, prod):
    """The tracking costs of several steps at once, ``[step, r, c]``
    (``prev_lam[step]``, ``prev_vec[step]``, ..., ``prod[step] =
    prev_vec^H vec``): ``1 - MAC`` plus ``0.1 |delta lambda| /
    max(1, |lambda|max)``, one stacked call instead of one per step
    (:func:`_track_cost` is one step of it).  The tracking takes a step's
    rows in LAPACK's order and permutes the costs to the branches' order
    afterwards; :func:`track` on
    the permuted rows differs from that only in the round-off of the
    columns' squared norms (``numpy``'s sum along the first axis is not
    independent of a column's position: ~1e-16), far below ``TIE_MARGIN``."""
    num = np.abs(prod) ** 2
    den = np.add.reduce(np.abs(prev_vec) ** 2, 1)[:, :, None] * np.add.reduce(np.abs(vec) ** 2, 1)[:, None, :]
    mac = num / np.maximum(den, _TINY)
    scale = np.maximum(1.0, np.abs(prev_lam).max(axis=1))[:, None, None]
    return (1.0 - mac) + 0.1 * np.abs(prev_lam[:, :, None] - lam[:, None, :]) / scale


def track(prev_lam, prev_vec, lam, vec):
    """Permutation of (lam, vec) continuing the previous branches."""
    cols = branch_assignment(prev_lam, lam, _track_cost(prev_lam, prev_vec, lam, vec))
    return lam[cols], vec[:, cols]


def branch_assignment(prev_lam, lam, cost, mirrors=None):
    """:func:`assignment` of the branches ``prev_lam`` (rows of ``cost``) to
    the eigenvalues ``lam`` (its columns), its exact ties between an
    assignment and its complex conjugate decided by :func:`_conjugate_ties`
    (``mirrors``: the conjugate partners of the rows and of the columns,
    :func:`_conjugate_partners` of each, if known)."""
    return _conjugate_ties(prev_lam, lam, assignment(cost), cost, mirrors)


def _conjugate_partners(values):
    """Index of each value's exact complex conjugate among ``values`` (itself
    for a real value), or ``None`` where that is not an involution (a
    complex value without its conjugate, or repeated values that pair
    ambiguously): :func:`_stacked_conjugate_partners` of one set."""
    partner = _stacked_conjugate_partners(values[None])[0]
    return None if partner[0] < 0 else partner


def _stacked_conjugate_partners(values):
    """The conjugate partners of every row of ``values[point, k]`` at once
    (:func:`_conjugate_partners`): ``[point, k]``, a row of ``-1`` where
    they are not an involution.  The tracking computes them once per
    point of its undecided steps: a point's partners serve as the columns'
    of the step into it and, through :func:`_permuted_partners`, as the
    rows' of the step out of it."""
    points, n = values.shape
    own = np.arange(n)
    match = values[:, :, None] == np.conj(values)[:, None, :]
    partner = np.where(values.imag == 0.0, own, match.argmax(axis=2))
    # a real value matches itself, a complex one its first match if it has
    # one: every value's partner matches it where every row has a match
    ok = match.any(axis=2).all(axis=1)
    flat = (partner + n * np.arange(points)[:, None]).ravel()    # partner[p, partner[p, k]]
    ok &= (partner.ravel()[flat].reshape(points, n) == own).all(axis=1)
    partner[~ok] = -1
    return partner


def _permuted_partners(partner, order):
    """:func:`_conjugate_partners` of ``values[order]`` from ``partner``,
    those of ``values`` (``None`` where that is ``-1``, not an involution).
    Where the partners are an involution every complex value's conjugate is
    unique (a repeated complex value makes them none), so they do not
    depend on the order: the partner of ``order[r]`` sits at row
    ``order^-1[partner[order[r]]]``."""
    if partner[0] < 0:
        return None
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    return inverse[partner[order]]


def _conjugate_ties(prev_lam, lam, cols, cost, mirrors=None):
    """The assignment ``cols`` of the rows ``prev_lam`` to the columns ``lam``,
    or its mirror image, chosen one way where both are optimal.

    A real state matrix's complex eigenvalues come in exact conjugate pairs
    with conjugate eigenvectors (LAPACK), so conjugating a row's and a
    column's eigenpair leaves their tracking cost as it is, to the bit
    (``|a^H b| = |conj(a)^H conj(b)|``, the same distance).  The mirror of
    an assignment, ``r -> conj(cols[conj(r)])``, then costs exactly as much;
    where it differs from the assignment, both are optimal and round-off of
    the matrices (or LAPACK's order of the roots) would pick one: where a
    complex pair turns into two real roots, or into a real root and a
    member of another pair, and the reverse.  Of the rows the two move, the
    one with the largest ``(Im, Re)`` eigenvalue takes the column with the
    larger ``(Im, Re)``: the pair member with ``Im > 0`` continues by the
    larger real root, and two real roots that join into a pair give the
    larger one the member with ``Im > 0``, so a pair that splits and joins
    again keeps its order.  Nothing changes where the mirror is the
    assignment itself (every step decided without a tie), where the costs
    are not symmetric (a complex matrix) or where repeated eigenvalues make
    the choice ambiguous.  ``mirrors``: :func:`_conjugate_partners` of
    ``prev_lam`` and of ``lam``, if known."""
    row_mirror, col_mirror = mirrors or (_conjugate_partners(prev_lam), _conjugate_partners(lam))
    if row_mirror is None or col_mirror is None:
        return cols
    mirrored = col_mirror[cols[row_mirror]]
    moved = np.flatnonzero(mirrored != cols)
    if not moved.size:
        return cols
    rows = np.arange(cols.size)
    if abs(cost[rows, mirrored].sum() - cost[rows, cols].sum()) > TIE_MARGIN:
        return cols
    keys = [(v.imag, v.real) for v in prev_lam[moved].tolist()]
    top = max(keys)
    if keys.count(top) > 1:
        return cols
    r = int(moved[keys.index(top)])
    mine, theirs = complex(lam[cols[r]]), complex(lam[mirrored[r]])
    if (theirs.imag, theirs.real) > (mine.imag, mine.real):
        return mirrored
    return cols


def assignment(cost):
    """Columns of the minimum-cost assignment of the rows of ``cost``.  When
    every row's cheapest column is a different one, that choice is optimal
    (it reaches the lower bound, the sum of the row minima) and the general
    solver is not needed."""
    cols = np.argmin(cost, axis=1)
    ordered = np.sort(cols)
    if (ordered[1:] != ordered[:-1]).all():
        return cols
    return linear_sum_assignment(cost)[1]


def structural_branches(system, lam, vec, struct_labels, struct_shapes, omega_ref):
    """Indices of the eigenvalues that continue the structural modes (one per
    mode, ``Im(lambda) > 0``, assigned by the MAC of their displacement part
    with the mode shapes) and, for every eigenvalue, the label of the mode it
    resembles most (``"lag"`` if none)."""
    disp = system.basis @ vec[:system.n_struct]            # structural parts of all eigenvectors
    mac = _mac(struct_shapes, disp)                       # [mode, eigenvalue]
    labels = [struct_labels[best] if top > 0.3 else "lag"
              for best, top in zip(np.argmax(mac, axis=0).tolist(), mac.max(axis=0).tolist())]
    candidates = np.flatnonzero(lam.imag > REAL_TOL * omega_ref)
    rows, cols = linear_sum_assignment(-mac[:, candidates])
    order = np.argsort(rows)
    branches = [int(candidates[cols[i]]) for i in order]
    return branches, [struct_labels[rows[i]] for i in order], labels


def switch_mask(case, vary, value):
    """Quadrature points whose local Mach number exceeds ``aero.mach_switch``
    at ``vary = value`` (the mixed model's compressible region there)."""
    from twbgen.aeroelastic import flow_at
    c = set_parameter(case, vary, value)
    struct = structural_model(c)
    _, mach = flow_at(c, struct.z, is_rotating(c, vary))
    from twbgen.aero.validity import compressible_mask
    return struct.z, compressible_mask(c, struct.z, mach)


def _first_chunk_points(sweep):
    """Points in the grid's first chunk (:func:`_track_grid`): as many
    state matrices as ``CHUNK_ENTRIES`` entries hold; while the state size is
    unknown, the first point alone."""
    size = sweep.model.state_size()
    return 1 if size is None else max(1, CHUNK_ENTRIES // (size * size))


def _first_chunk(sweep, values):
    """The state matrices of the grid's first chunk and the route's basis
    at ``values[0]`` (:meth:`AeroelasticModel.states_and_first_basis`: a
    rotor-speed sweep's modes there solved once, for the matrices and for
    the structural labels)."""
    return sweep.matrices_and_first_basis(values[:_first_chunk_points(sweep)])


def _track_grid(sweep, values, omega_ref, progress=False, first=None):
    """The grid along P, solved in chunks of stacked eigen-decompositions and
    tracked by eigenvector correlation: ``raw[j]`` are point j's eigenvalues
    in LAPACK's order, ``perm[j][b]`` the one that continues branch b (branch
    b = eigenvalue b of the first point); ``kept_vec`` the raw eigenvectors of
    point 0 and of the first unstable point and its predecessor.  The
    assignment of a step does not depend on the order of its rows, so the
    steps are solved on the raw orders, all of a chunk at once, and composed
    afterwards.  ``first``: the state matrices of the first points, if
    built already (:func:`_first_chunk`: a chunk's), solved as one chunk."""
    vary = sweep.vary
    count = values.size
    raw = perm = None
    kept_vec = {}        # raw eigenvectors of point 0 and of the first unstable point and its predecessor
    first_unstable = None
    collided = False
    last = None
    chunk = _first_chunk_points(sweep)     # points per chunk
    start = 0
    while start < count:
        given = first if start == 0 else None
        stop = min(count, start + (chunk if given is None else len(given)))
        block = values[start:stop]
        lam_c, vec_c = sweep.solve(sweep.matrices(block) if given is None else given, block)
        if raw is None:
            n_eig = lam_c.shape[1]
            raw = np.empty((count, n_eig), dtype=complex)
            perm = np.empty((count, n_eig), dtype=np.intp)
            perm[0] = np.arange(n_eig)
            kept_vec[0] = vec_c[0]
            chunk = max(1, CHUNK_ENTRIES // (n_eig * n_eig))
        raw[start:stop] = lam_c
        # steps j -> j + 1 for j = first .. stop - 2
        if last is not None:
            first, lam0, vec0, lam_next, vec_next = start - 1, last[0], last[1], lam_c, vec_c
        else:
            first, lam0, vec0, lam_next, vec_next = 0, lam_c[0], vec_c[0], lam_c[1:], vec_c[1:]
        if collided:
            prev_lam, prods = _step_products(lam0, vec0, lam_next, vec_next)
            cols = np.full(prods.shape[:2], -1, dtype=np.intp)
            firsts = np.concatenate([vec0[None], vec_next[:-1]])
            costs = dict(enumerate(_stacked_track_costs(prev_lam, firsts, lam_next, vec_next, prods)))
        else:
            # the single-precision screen; the steps it leaves go to track()
            # with their double products (a margin of 1e-12 instead of the
            # screen's ~1e-5 decides almost none of them: their ties are
            # exact, mostly a complex pair meeting the real axis)
            prev_lam, screen = _step_products(lam0, vec0, lam_next, vec_next, dtype=np.complex64)
            cols = _screened_assignments(prev_lam, lam_next, screen)
            left = np.flatnonzero(cols[:, 0] < 0)
            costs = {}      # :func:`track`'s costs of the steps left, rows in LAPACK's order
            if left.size:
                firsts = np.stack([vec0 if jj == 0 else vec_next[jj - 1] for jj in left.tolist()])
                prods = _exact_products(firsts, vec_next[left])
                costs = dict(zip(left.tolist(), _stacked_track_costs(prev_lam[left], firsts, lam_next[left],
                                                                     vec_next[left], prods)))
            # where every step collided (repeated lag eigenvalues) the next
            # chunk goes to track() directly: the screen would not decide
            collided = cols.shape[0] > 1 and bool((cols[:, 0] < 0).all())
        undecided = cols[:, 0] < 0
        partners = _undecided_partners(raw, first, undecided)
        for jj, left_to_track in enumerate(undecided.tolist()):    # Python bools: no scalar per step
            j = first + jj
            if not left_to_track:
                perm[j + 1] = cols[jj][perm[j]]
            else:      # :func:`track` itself, on the branches in their order (its
                # costs are the stacked ones of the step, rows permuted)
                cost = costs[jj][perm[j]]
                col_mirror = partners[j + 1] if partners[j + 1][0] >= 0 else None
                mirrors = (_permuted_partners(partners[j], perm[j]), col_mirror)
                perm[j + 1] = branch_assignment(raw[j][perm[j]], lam_c[j + 1 - start], cost, mirrors)
        if first_unstable is None:
            bad = (lam_c.real > GROWTH_TOL * np.maximum(np.abs(lam_c), omega_ref)).any(axis=1)
            if bad.any():
                first_unstable = start + int(np.argmax(bad))
                for j in (first_unstable - 1, first_unstable):
                    if j >= start:
                        kept_vec[j] = vec_c[j - start]
                    elif j >= 0:
                        kept_vec[j] = last[1]
        last = (lam_c[-1], vec_c[-1])
        start = stop
        if progress:
            _progress.update(f"flutter: {stop}/{count} {vary} = {block[-1]:.4g}")
    if progress:
        _progress.finish()
    return raw, perm, kept_vec


def _undecided_partners(raw, first, undecided):
    """The conjugate partners (:func:`_stacked_conjugate_partners`, raw
    order) of both points of every step ``first + jj`` that ``undecided``
    leaves to :func:`track`, by point: one stacked call for a chunk instead
    of two per step."""
    steps = first + np.flatnonzero(undecided)
    if not steps.size:
        return {}
    involved = np.zeros(raw.shape[0], dtype=bool)
    involved[steps] = involved[steps + 1] = True
    points = np.flatnonzero(involved)
    return dict(zip(points.tolist(), _stacked_conjugate_partners(raw[points])))


# Refinement of the critical point (:func:`_secant_critical`): the critical
# value is accepted when the next step is below CRITICAL_VTOL of the bracket's
# larger end (Brent's method, the fallback, stops at 1e-6), in at most
# CRITICAL_STEPS state matrices.  The branch's eigenpair at each: INVERSE_STEPS
# shifted inverse iterations, then Newton's method on the bordered system
# (at most PAIR_STEPS steps, until a correction is below PAIR_TOL relative;
# applied, it leaves ~its square).
CRITICAL_VTOL = 1e-8
CRITICAL_STEPS = 6
INVERSE_STEPS = 1
PAIR_STEPS = 6
PAIR_TOL = 1e-6
# Checks at the accepted point: distance of the eigenvalue that the full
# decomposition assigns to the branch from the iterated one (fraction of
# max(|lambda|, omega_ref)), and 1 - MAC of their eigenvectors.  Where the
# eigenvalues alone decide (:func:`_choice_from_spectrum`): the other
# eigenvalues farther than PAIR_SEPARATION from the iterated one (same
# scale), and their distance terms of the choice's cost beyond its cost by
# CHOICE_MARGIN.
PAIR_MATCH = 1e-8
PAIR_SEPARATION = 1e-6
CHOICE_MARGIN = 1e-9


class _Bracket:
    """The grid interval ``[values[i], values[i + 1]]`` in which the tracked
    branch's growth rate changes sign, with the branch's eigenpairs at both
    ends and the eigen-decompositions solved in it, by parameter value."""

    def __init__(self, sweep, values, i, lam_ends, raw_ends, vec_ends, cols, omega_ref):
        self.sweep, self.values, self.i, self.omega_ref = sweep, values, i, omega_ref
        self.lo, self.hi = float(values[i]), float(values[i + 1])
        self.lam_lo, self.lam_hi = lam_ends
        self.ref_vec = vec_ends[0][:, cols[0]]          # the branch at the lower end
        self.hi_vec = vec_ends[1][:, cols[1]]
        # the bracket's ends are grid points: their solves are reused
        self.solved = {self.lo: (raw_ends[0], vec_ends[0]), self.hi: (raw_ends[1], vec_ends[1])}
        self.chosen = {}                                # growth_at's answers, by value

    def fraction(self, value):
        values, i = self.values, self.i
        return (value - values[i]) / (values[i + 1] - values[i])

    def guess(self, value):
        """The branch's eigenvalue interpolated linearly between the ends."""
        return self.lam_lo + self.fraction(value) * (self.lam_hi - self.lam_lo)

    def growth_at(self, value):
        """Re(lambda) of the tracked branch and lambda: the eigenvalue whose
        vector correlates best with the branch's, near the interpolated
        eigenvalue (one full eigen-decomposition at ``value``, kept)."""
        value = float(value)
        if value in self.chosen:
            return self.chosen[value]
        if value not in self.solved:
            self.solved[value] = self.sweep.eigenpairs(value)
        l2, v2 = self.solved[value]
        cost = (1.0 - _mac(self.ref_vec[:, None], v2)[0]) + self.distance_terms(value, l2)
        j = int(np.argmin(cost))
        self.chosen[value] = l2[j].real, l2[j], v2[:, j]
        return self.chosen[value]

    def distance_terms(self, value, eigenvalues):
        """The distance term of :meth:`growth_at`'s cost for each of
        ``eigenvalues`` at ``value``: ``|lambda - guess| / max(|guess|,
        omega_ref)``, ``guess`` the interpolated eigenvalue (the other term,
        ``1 - MAC`` with the branch's vector, is not negative)."""
        guess = self.guess(value)
        return np.abs(eigenvalues - guess) / max(abs(guess), self.omega_ref)

    def start_vector(self, t):
        """The branch's eigenvector interpolated between the ends, the upper
        one turned to the phase of the lower one."""
        phase = np.vdot(self.hi_vec, self.ref_vec)
        hi = self.hi_vec * (phase / abs(phase)) if abs(phase) > 0.0 else self.hi_vec
        return (1.0 - t) * self.ref_vec + t * hi

    def state_derivative(self, value):
        """``dA/dP`` at ``value`` where it is exact and in the coordinates of
        the grid: a speed sweep with the speed-affine split (fixed modal
        basis), ``A = A0 + s A1 + s^2 A2``, ``s = U / U_ref``, so
        ``dA/dU = (A1 + 2 s A2) / U_ref``; ``None`` elsewhere."""
        model = self.sweep.model
        if self.sweep.vary != "speed" or model.affine is None \
                or model.point(value)["omega"] != model.base["omega"]:
            return None
        U_ref, (_, A1, A2) = model.affine
        return (A1 + (2.0 * value / U_ref) * A2) / U_ref


def _norm(x):
    """2-norm of a complex vector: ``numpy.linalg.norm``'s operations for
    one, without its wrapper."""
    return math.sqrt(x.real.dot(x.real) + x.imag.dot(x.imag))


def _solve_small(A, b, overwrite=False):
    """``A^-1 b`` for a small complex ``A`` (LAPACK's ``zgesv``, as
    ``numpy.linalg.solve`` calls it, bit for bit, without its wrapper's
    checks: a few calls per refinement step); ``None`` where ``A`` is
    singular.  ``overwrite``: ``A`` and ``b`` are scratch, Fortran-ordered
    complex arrays that LAPACK factors and solves in place (no copies)."""
    _, _, x, info = _zgesv(A, b, overwrite_a=overwrite, overwrite_b=overwrite)
    return x if info == 0 else None


def _bordered_solve(A, x, lam, c, dA=None):
    """Newton's correction ``(p, alpha)`` of the eigenpair ``(x, lambda)`` of
    ``A`` on the bordered system ``(A - lambda I) x = 0``, ``c^H x = 1``:
    with ``M = [[A - lambda I, -x], [c^H, 0]]`` (nonsingular at a simple
    eigenvalue; quadratic convergence), ``M [p; alpha] = [-(A x - lambda x); 1 - c^H x]``;
    and, given ``dA = dA/dP``, ``beta = dlambda/dP`` from
    ``M [q; beta] = [-dA x; 0]`` (else ``None``).  ``None`` where ``M`` is
    singular."""
    n = x.size
    # built in Fortran order, as LAPACK takes it, and solved in place
    M = np.empty((n + 1, n + 1), dtype=complex, order="F")
    M[:n, :n] = A
    M.T.reshape(-1)[:n * (n + 2):n + 2] -= lam      # the diagonal of A - lambda I
    M[:n, n] = -x
    M[n, :n] = np.conj(c)
    M[n, n] = 0.0
    rhs = np.zeros((n + 1, 1 if dA is None else 2), dtype=complex, order="F")
    rhs[:n, 0] = lam * x - A @ x
    rhs[n, 0] = 1.0 - np.vdot(c, x)
    if dA is not None:
        rhs[:n, 1] = -(dA @ x)
    sol = _solve_small(M, rhs, overwrite=True)
    if sol is None or not np.isfinite(sol).all():
        return None
    return sol[:n, 0], sol[n, 0], (None if dA is None else sol[n, 1])


def _eigenpair_near(A, shift, start, omega_ref, dA=None):
    """The eigenpair of ``A`` whose eigenvalue is nearest ``shift``: shifted
    inverse iteration from ``start`` (``INVERSE_STEPS`` solves with
    ``A - shift I``; any start vector that is not deficient in the wanted
    one, whatever basis it came from), the Rayleigh quotient, then Newton's
    method on the bordered system (:func:`_bordered_solve`), with
    ``dlambda/dP`` if ``dA = dA/dP`` is given (else ``None``).  Only the
    matrix at one P is used: nothing assumes that the state coordinates are
    continuous in P (the modal basis of a rotor-speed sweep is solved anew
    at each P).  ``None`` if it does not converge."""
    shifted = A.astype(complex)
    shifted.flat[::A.shape[0] + 1] -= shift
    x = np.asarray(start, dtype=complex)
    for _ in builtins.range(INVERSE_STEPS):
        x = _solve_small(shifted, x)
        if x is None:
            return None
        x /= _norm(x)
    if not np.isfinite(x).all():
        return None
    lam = np.vdot(x, A @ x)                        # Rayleigh quotient, |x| = 1
    c = x.copy()                                   # c^H x = 1
    for _ in builtins.range(PAIR_STEPS):
        step = _bordered_solve(A, x, lam, c, dA)
        if step is None:
            return None
        p, alpha, beta = step
        x, lam = x + p, lam + alpha
        if _norm(p) <= PAIR_TOL * _norm(x) and abs(alpha) <= PAIR_TOL * max(abs(lam), omega_ref):
            return x, lam, beta
    return None


def _next_root(points):
    """The zero of ``Re(lambda)`` over P by inverse quadratic interpolation
    through the three points ``(P, Re lambda)`` of least ``|Re lambda|``
    (secant through two where their growth rates are not distinct)."""
    (p0, g0), (p1, g1), (p2, g2) = sorted(points, key=lambda pg: abs(pg[1]))[:3]
    if g0 != g1 and g0 != g2 and g1 != g2:
        return (p0 * g1 * g2 / ((g0 - g1) * (g0 - g2)) + p1 * g0 * g2 / ((g1 - g0) * (g1 - g2))
                + p2 * g0 * g1 / ((g2 - g0) * (g2 - g1)))
    return p0 - g0 * (p1 - p0) / (g1 - g0) if g1 != g0 else p0


def _predicted(known, value):
    """The branch's eigenvalue at ``value`` interpolated (or extrapolated)
    linearly from the two known points ``(P, lambda)`` nearest it."""
    (p0, l0), (p1, l1) = sorted(known, key=lambda pl: abs(pl[0] - value))[:2]
    return l0 + (value - p0) * (l1 - l0) / (p1 - p0)


def _secant_critical(bracket, g_lo, g_hi):
    """The critical value from the branch's eigenvalues: Newton's method on
    ``Re(lambda(P)) = 0`` where ``dA/dP`` is exact in the grid's coordinates
    (:meth:`_Bracket.state_derivative`; ``dlambda/dP`` from the bordered
    system), else inverse quadratic interpolation (:func:`_next_root`;
    Brent's method without its bisection and tolerance steps), the branch's
    eigenvalue at each P the one nearest its prediction from the points
    known (:func:`_predicted`, :func:`_eigenpair_near`): one state matrix
    and a few linear solves per P instead of a full eigen-decomposition.
    Started from the grid: the bracket's ends and P where their growth
    rates interpolate to zero.

    Accepted, at the last P solved, when the next step is below
    ``CRITICAL_VTOL`` and the point is the tracked branch's: every P inside
    the sign change found so far; the full spectrum there, whose
    eigenvalue for the branch (the choice of :meth:`_Bracket.growth_at`,
    MAC with the branch's vector and distance to the interpolated
    eigenvalue, as for Brent's method) is the iterated one, its eigenvector
    too, and whose growth rate over the last secant slope is below
    ``CRITICAL_VTOL`` too: the eigenvalues alone where they decide that
    choice (:func:`_choice_from_spectrum`: a simple eigenvalue, no other
    near enough to be chosen), else one full eigen-decomposition.  Tried
    only where that choice at both ends is
    the tracked eigenvalue.  ``None`` otherwise (Brent's method decides)."""
    lo, hi = bracket.lo, bracket.hi
    if bracket.growth_at(lo)[1] != bracket.lam_lo or bracket.growth_at(hi)[1] != bracket.lam_hi:
        return None
    scale = max(abs(lo), abs(hi))
    known = [(lo, complex(bracket.lam_lo)), (hi, complex(bracket.lam_hi))]
    below, above = lo, hi                          # Re(lambda) < 0 at ``below``, > 0 at ``above``
    t = -g_lo / (g_hi - g_lo)
    value = lo + t * (hi - lo)
    x = bracket.start_vector(t)
    for _ in builtins.range(CRITICAL_STEPS):
        A = bracket.sweep.matrices([value])[0]
        pair = _eigenpair_near(A, _predicted(known, value), x, bracket.omega_ref, bracket.state_derivative(value))
        if pair is None:
            return None
        x, lam, beta = pair
        known.append((value, lam))
        if lam.real < 0.0:
            below = value
        else:
            above = value
        inside = (min(below, above), max(below, above))
        following = value - lam.real / beta.real if beta is not None and beta.real != 0.0 else None
        if following is None or not inside[0] <= following <= inside[1]:     # no Newton step: interpolate
            following = _next_root([(p, l.real) for p, l in known])
        if abs(following - value) <= CRITICAL_VTOL * scale:
            break
        if not inside[0] < following < inside[1]:
            return None
        value = following
    else:
        return None
    (p1, l1), (p2, l2) = sorted(known[:-1], key=lambda pl: abs(pl[0] - value))[0], known[-1]
    slope = (l2.real - l1.real) / (p2 - p1)
    lam_full = _choice_from_spectrum(bracket, A, value, lam, x)
    if lam_full is None:        # the eigenvalues alone do not decide: the full decomposition
        bracket.solved[value] = tuple(a[0] for a in bracket.sweep.solve(A[None], [value]))
        _, lam_full, vec_full = bracket.growth_at(value)
        if abs(lam_full - lam) > PAIR_MATCH * max(abs(lam), bracket.omega_ref) \
                or _mac(x[:, None], vec_full[:, None])[0, 0] < 1.0 - PAIR_MATCH:
            return None
    if not abs(lam_full.real) <= 2.0 * CRITICAL_VTOL * scale * abs(slope):
        return None
    return value


def _choice_from_spectrum(bracket, A, value, lam, x):
    """The eigenvalue that :meth:`_Bracket.growth_at` would choose at the
    accepted ``value`` for the iterated eigenpair ``(x, lam)``, from the
    eigenvalues of ``A`` alone (:meth:`_Sweep.spectrum`), where they decide
    it; else ``None`` (the full decomposition decides).  They decide where

    * one eigenvalue matches ``lam`` within ``PAIR_MATCH`` and every other
      is farther than ``PAIR_SEPARATION`` from it (a simple eigenvalue: its
      eigenvector is ``x``, which the full decomposition's matches to
      round-off, well within ``1 - MAC <= PAIR_MATCH``), and
    * every other eigenvalue's distance term of the choice's cost alone
      exceeds the matched one's whole cost (``1 - MAC`` with the branch's
      vector, ``x`` standing for its eigenvector, plus its distance term)
      by ``CHOICE_MARGIN``: the ``1 - MAC`` term is not negative, so none of
      them can be chosen.

    The choice is then recorded as :meth:`_Bracket.growth_at`'s at ``value``
    (the matched eigenvalue, ``x`` normalised)."""
    spectrum = bracket.sweep.spectrum(A, value)
    if spectrum is None:
        return None
    scale = max(abs(lam), bracket.omega_ref)
    gap = np.abs(spectrum - lam)
    j = int(np.argmin(gap))
    gap[j] = np.inf
    if abs(spectrum[j] - lam) > PAIR_MATCH * scale or gap.min() <= PAIR_SEPARATION * scale:
        return None
    distance = bracket.distance_terms(value, spectrum)
    own = (1.0 - _mac(bracket.ref_vec[:, None], x[:, None])[0, 0]) + distance[j]
    distance[j] = np.inf
    if not distance.min() > own + CHOICE_MARGIN:
        return None
    bracket.chosen[value] = spectrum[j].real, spectrum[j], x / _norm(x)
    return spectrum[j]


def _refine(bracket, grid_lo, grid_hi, smooth=True):
    """The critical value in the bracket and the branch's eigenvalue there:
    ``Re(lambda) = 0`` of the branch re-identified at the bracket's ends
    (:meth:`_Bracket.growth_at`), by Newton steps or interpolation on the
    branch's eigenvalues, each from inverse iteration and Newton's method on
    the bordered eigen-system (:func:`_secant_critical`; not where A jumps
    along P: the mixed model's regions following the operating point) and, where
    that fails, by Brent's method to 1e-6 relative; by linear interpolation of
    the grid's growth rates ``grid_lo, grid_hi`` if the re-identified branch
    does not change sign."""
    lo, hi = bracket.lo, bracket.hi
    # The critical point is Re(lambda) = 0 of the branch.  GROWTH_TOL only
    # decides which grid points count as unstable (round-off of neutral
    # modes); refining its threshold instead of zero put weak branches late
    # (the -45 deg 1C branch: 96.30 m/s for a zero at 94.24 m/s).
    g_lo, g_hi = bracket.growth_at(lo)[0], bracket.growth_at(hi)[0]
    if g_lo < 0.0 < g_hi:
        p_crit = _secant_critical(bracket, g_lo, g_hi) if smooth else None
        if p_crit is None:
            p_crit = brentq(lambda v: bracket.growth_at(v)[0], bracket.values[bracket.i],
                            bracket.values[bracket.i + 1], xtol=1e-6 * abs(hi), rtol=1e-6)
    else:   # the branch was re-identified differently: interpolate the grid values
        p_crit = float(lo + (hi - lo) * (-grid_lo) / (grid_hi - grid_lo))
    return p_crit, bracket.growth_at(p_crit)[1]


def flutter(case, vary="speed", range=(0.0, 1.0), points=41, route="modal", modes=None, progress=False,
            switch="follow"):
    """Linear stability along ``vary`` over ``range``; see the module docstring.

    ``switch`` (mixed model): ``"follow"`` re-evaluates the incompressible and
    compressible regions at every operating point; ``"fixed"`` takes them from
    a first incompressible (Wagner) solution at its critical point and keeps
    them along the sweep, as the thesis does (5.2.6.2)."""
    lo, hi = float(range[0]), float(range[1])
    check_vary(case, vary, lo, hi)
    if switch not in ("follow", "fixed"):
        raise CaseError(f"--switch: expected 'follow' or 'fixed', got {switch!r}")
    fixed = None
    if switch == "fixed" and case.aero.model == "mixed":
        first = flutter(case.with_overrides({"aero.model": "wagner"}), vary, (lo, hi), points, route, modes)
        if first.critical is None:
            raise NumericalError("--switch fixed: the incompressible solution finds no instability in the "
                                 "range, so there is no operating point to fix the switch at")
        fixed = switch_mask(case, vary, first.critical)[1]
    sweep = _Sweep(case, vary, route, modes, compressible=fixed)
    values = np.linspace(lo, hi, int(points))
    # structural labels at the first point (the modal route's basis there is
    # those modes: the model's, not solved again; a rotor-speed sweep's
    # those of the grid's first state matrix, built here for _track_grid)
    struct0 = sweep.struct or sweep.structure_at(values[0])
    m = int(modes or case.solver.modes)
    first_states, basis0 = _first_chunk(sweep, values)
    if sweep.model.fixed_modes is not None and sweep.model.modes == m:
        w2, phi = sweep.model.fixed_modes
    elif route == "modal" and sweep.model.modes == m:
        phi = basis0
        w2 = np.einsum("ik,ij,jk->k", phi, struct0.K, phi)
    else:
        w2, phi = structural_modes(struct0, m)
    struct_labels = label_modes(energy_fractions(struct0, phi))
    omega_ref = math.sqrt(max(w2[0], 1e-30))
    raw, perm, kept_vec = _track_grid(sweep, values, omega_ref, progress, first_states)
    tracked = np.take_along_axis(raw, perm, axis=1)          # [point, branch]
    keep, keep_labels, labels = structural_branches(_Coordinates(basis0, basis0.shape[1]), raw[0], kept_vec[0],
                                                    struct_labels, phi, omega_ref)
    growth = tracked.real
    freq = np.abs(tracked.imag)
    # The critical branch: the first sign change of Re(lambda) along the grid
    # among all tracked eigenvalues.
    critical = None
    mags = np.abs(tracked)
    unstable = growth > GROWTH_TOL * np.maximum(mags, omega_ref)
    steps = np.flatnonzero((~unstable[:-1] & unstable[1:]).any(axis=1))
    if steps.size:
        i = int(steps[0])
        crossing = np.flatnonzero(~unstable[i] & unstable[i + 1])
        critical = (i, int(crossing[np.argmax(growth[i + 1, crossing])]))
    result_branches = keep
    br_labels = keep_labels
    branch_of = dict(zip(keep, keep_labels))
    kb = np.asarray(result_branches, dtype=np.intp)
    damping = (-growth[:, kb] / np.maximum(mags[:, kb], 1e-30)).tolist()
    base = dict(vary=vary, values=values.tolist(), branch_labels=br_labels,
                frequencies_hz=(freq[:, kb] / (2 * math.pi)).tolist(),
                growth_rates=growth[:, kb].tolist(),
                damping=damping, route=route, title=case.title, switch=switch)
    if unstable[0].any():
        # already unstable at the lower end: say so instead of reporting a later crossing
        k = int(np.flatnonzero(unstable[0])[np.argmax(growth[0, unstable[0]])])
        w = abs(tracked[0, k].imag)
        kind = "flutter" if w > REAL_TOL * omega_ref else "divergence"
        w = w if kind == "flutter" else 0.0
        return FlutterResult(kind, critical=float(values[0]), frequency_hz=float(w / (2 * math.pi)),
                             frequency_rad_s=float(w), mode=branch_of.get(k, labels[k]),
                             unstable_at_start=True, **base)
    if critical is None:
        return FlutterResult("none", critical=None, frequency_hz=None, frequency_rad_s=None, mode=None, **base)
    i, k = critical
    bracket = _Bracket(sweep, values, i, (tracked[i, k], tracked[i + 1, k]),
                       (raw[i], raw[i + 1]), (kept_vec[i], kept_vec[i + 1]),
                       (perm[i, k], perm[i + 1, k]), omega_ref)
    p_crit, lam_c = _refine(bracket, growth[i, k], growth[i + 1, k],
                            smooth=not (case.aero.model == "mixed" and fixed is None))
    if case.aero.model == "mixed":
        zq, mask = sweep.model.switch_mask(p_crit) if fixed is None else (sweep.struct_z(), fixed)
        base["switch_point_m"] = float(zq[mask].min()) if mask.any() else None
    w = abs(lam_c.imag)
    kind = "flutter" if w > REAL_TOL * omega_ref else "divergence"
    if kind == "divergence":
        w = 0.0
    return FlutterResult(kind, critical=float(p_crit), frequency_hz=float(w / (2 * math.pi)),
                         frequency_rad_s=float(w), mode=branch_of.get(k, labels[k]), **base)


# ``twbgen.flutter(case, ...)``: the analysis with the command's options and checks.
from twbgen.analyses import callable_module as _callable_module  # noqa: E402

_callable_module(__name__, "flutter")
