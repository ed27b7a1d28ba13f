"""The aeroelastic model of a case prepared once for many operating points.

A flutter sweep evaluates the state matrix ``x' = A x`` of
:mod:`twbgen.aeroelastic` at a few dozen values of one parameter (speed,
Mach number, rotor speed or inflow) and at every step of the critical point's
refinement.  Everything that does not depend on that parameter is built here
once: the structural operators (at rest and at 1 rad/s when the rotor speed
varies: ``G`` is linear and ``K`` quadratic in Omega, :meth:`StructuralModel.at_omega`),
the quadrature, trial functions, semi-chords, offsets and lift slopes of the
strips, the modal basis and the projected structural matrices.  No case file
or blade file is read again and no :class:`~twbgen.case.Case` is rebuilt per
point.

Speed-affine split (fixed wing, Wagner strips): the strip loads are
``rho b^2 (...)`` (apparent mass), ``rho U b C (...)`` (damping, lag decay
``beta U cos(L) / b``) and ``rho U^2 b C (...)`` (stiffness) (thesis 3-23..3-31,
4-49..4-51), with a lift slope that does not depend on U (M = 0 on Wagner
strips, 3-29).  The left-hand side ``diag(I, Ms + Ma, E)`` of the first-order
form (``AeroOperators.state_matrix``) is then independent of U and its
right-hand side quadratic in U, so ``A(U) = A0 + s A1 + s^2 A2``, ``s = U / U_ref``,
exactly.  The three pieces come from the operators' parts by power of U
(:func:`twbgen.aero.operators.wagner_by_speed_power`: the generated kernel
knows each term's power, ``SPEED_POWER``, from SymPy), one quadrature; the
tests compare them with the direct assembly.

``model = AeroelasticModel(case, vary="speed")`` then ``model.system(value)``
returns the :class:`~twbgen.aeroelastic.AeroelasticSystem` at ``vary = value``;
``model.system_at(speed=..., omega=..., inflow=...)`` at an explicit operating
point.  The matrices equal those of
``build_system(case.with_overrides({VARY_KEYS[vary]: value}))`` to round-off
(tested).
"""
from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import replace
from typing import NamedTuple

import numpy as np
import scipy.linalg as sla
from scipy.linalg.lapack import dgesv as _dgesv

from twbgen.aero import lift_slope as lift_slope_mod
from twbgen.aero import operators as aero_ops
from twbgen.aeroelastic import ROUTES, AeroelasticSystem, is_rotating, offsets_at, structural_modes
from twbgen.case import VARY_KEYS
from twbgen.errors import CaseError, NumericalError
from twbgen.structure import assemble_structures, conditioning_hint, structural_inputs, structural_model

def state_matrix(ops, Ms, Cs, Ks):
    """``A`` of ``x' = A x``, ``x = [q, q', b]``: the same system as
    :meth:`twbgen.aero.operators.AeroOperators.state_matrix`, solved by
    blocks.  The left-hand side is block lower triangular,
    ``[[I, 0, 0], [0, Mt, 0], [0, -S2, E]]``, and ``E = I (x) Gram`` (one
    Gram matrix of the trial functions per lag field), so

        A_q = [0, I, 0],   A_q' = Mt^-1 [-Kt, -Ct, G],
        A_b = (I (x) Gram)^-1 ([S0, S1, -Lam] + S2 A_q')

    costs two small solves instead of one of the full size."""
    n, nl, N = ops.n_struct, ops.n_lag, ops.N
    Mt, Ct, Kt = Ms + ops.Ma, Cs + ops.Ca, Ks + ops.Ka
    dtype = np.result_type(Mt, ops.E)
    A = np.zeros((2 * n + nl, 2 * n + nl), dtype=dtype)
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n] = np.linalg.solve(Mt, np.hstack([-Kt, -Ct, ops.G]))
    if nl:
        rest = np.hstack([ops.S0, ops.S1, -ops.Lam]) + ops.S2 @ A[n:2 * n]
        gram = ops.E[:N, :N]
        A[2 * n:] = np.linalg.solve(gram, rest.reshape(nl // N, N, -1)).reshape(nl, -1)
    return A


def _solve_in_place(lhs, rhs):
    """``lhs^-1 rhs`` by LAPACK's ``dgesv`` (what ``numpy.linalg.solve``
    calls), on Fortran-ordered scratch arrays that it factors and overwrites
    (no copies, none of the wrapper's checks; the same solution, bit for
    bit, on the flutter cases: ``tests/test_prepared.py``).  A singular
    ``lhs`` raises ``numpy.linalg.LinAlgError`` as ``numpy.linalg.solve``
    does."""
    _, _, x, info = _dgesv(lhs, rhs, overwrite_a=1, overwrite_b=1)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    if info < 0:
        raise ValueError(f"dgesv: illegal value in argument {-info}")
    return x


def _block_gram(ops):
    """True if ``ops.E`` is ``I (x) Gram`` (what :func:`state_matrix` assumes)."""
    N, nl = ops.N, ops.n_lag
    if nl % N:
        return False
    return np.array_equal(ops.E, np.kron(np.eye(nl // N), ops.E[:N, :N]))


def _rest_and_spun(case):
    """The structural models at 0 and 1 rad/s (what
    :meth:`StructuralModel.at_omega` combines), from one set of the
    rotor-speed independent inputs; equal to ``structural_model(case,
    omega=0.0)`` and ``(case, omega=1.0)``."""
    if case.structure.kind == "typical_section":
        return structural_model(case, omega=0.0), structural_model(case, omega=1.0)
    inputs = structural_inputs(case, rotating=True)
    # one assembly at both speeds: the mass and elastic blocks are the same
    return tuple(assemble_structures(inputs, (0.0, 1.0)))


def _lower_inverse(L):
    """``L^-1`` of the lower Cholesky factor ``L`` (C-ordered, from
    ``np.linalg.cholesky``) by LAPACK's triangular solve against the
    identity: the call ``scipy.linalg.solve_triangular(L, I, lower=True)``
    makes (``trtrs`` on ``L^T``, transposed), without its checks and
    dispatch (a few microseconds, on the first rotor speed of a sweep)."""
    Linv, info = sla.lapack.dtrtrs(L.T, np.eye(L.shape[0]), lower=0, trans=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular matrix: resolution failed at diagonal {info - 1}")
    return Linv


def _field_groups(C0, D, n_fields, N):
    """The groups of fields that the standard-form rotating problem couples:
    the connected components of the graph whose nodes are the fields and
    whose edges are the off-diagonal field blocks of ``C0`` or ``D`` with a
    nonzero entry (an exact zero test: uncoupled fields give exact zeros,
    as ``L^-1`` of a block-diagonal ``M`` is block diagonal).  Each group is
    its unknowns' row indices (field-major, ``field * N + j``), groups in the
    order of their first field; one group when the layout is not ``n_fields``
    blocks of ``N`` rows."""
    if C0.shape[0] != n_fields * N:
        return [np.arange(C0.shape[0])]
    coupled = ((C0 != 0.0) | (D != 0.0)).reshape(n_fields, N, n_fields, N).any(axis=(1, 3))
    group = list(range(n_fields))              # union-find on the fields, labelled by the lowest field
    def root(f):
        while group[f] != f:
            f = group[f]
        return f
    for i, j in zip(*np.nonzero(coupled)):
        a, b = sorted((root(int(i)), root(int(j))))
        group[b] = a
    labels = [root(f) for f in range(n_fields)]
    return [np.concatenate([f * N + np.arange(N) for f in range(n_fields) if labels[f] == g])
            for g in sorted(set(labels))]


class _FieldBlocks:
    """The symmetric eigen-solve of ``C(Omega) = C0 + Omega^2 D`` by groups
    of uncoupled fields (:func:`_field_groups`): ``C`` is then block
    diagonal (exact zeros between groups), its eigenpairs are those of the
    groups' blocks, the eigenvectors zero outside their group's rows.  The
    blocks of groups of one size are solved by one stacked symmetric
    eigen-solve over points and groups (:func:`twbgen.small_eigh.eigh`:
    compiled tridiagonal QL, a third of the time of LAPACK's ``dsyevd`` on
    the 12 x 12 blocks of the NREL blade, which spends most of its time in
    call overhead at that size), and the lowest ``m`` eigenpairs of all groups are
    merged: each group's lowest ``min(m, size)`` are the candidates, put in
    group order (ascending within a group, as ``eigh`` returns them) and
    sorted per point by a stable sort of the eigenvalues, so that equal
    eigenvalues (ties between groups) keep the group of the lower first
    field first.  The modes equal the full solve's to round-off, up to sign
    and, within a repeated eigenvalue, the choice of basis of its
    eigenspace (the full solve's may mix the groups' vectors there)."""

    def __init__(self, groups, C0, D, m):
        self.n, self.m = C0.shape[0], m
        self.batches = []          # (group numbers, rows[group, row], C0 and D blocks[group, row, row])
        for size in dict.fromkeys(len(g) for g in groups):
            ids = [i for i, g in enumerate(groups) if len(g) == size]
            rows = np.stack([groups[i] for i in ids])
            blocks = tuple(X[rows[:, :, None], rows[:, None, :]] for X in (C0, D))
            self.batches.append((ids, rows) + blocks)
        # the candidates' columns, group by group in group order, and each
        # group's rows as a slice where they are contiguous (basic indexing)
        counts = [min(m, len(g)) for g in groups]
        self.columns = np.concatenate([[0], np.cumsum(counts)])
        self.rows = [slice(g[0], g[-1] + 1) if np.array_equal(g, np.arange(g[0], g[-1] + 1)) else g
                     for g in groups]

    def matrices(self, om2):
        """The groups' blocks of ``C0 + Omega^2 D`` at ``Omega^2 = om2``, one
        stack ``[point, group, row, row]`` per batch (what :meth:`eigh`
        solves)."""
        return [C0 + om2[:, None, None, None] * D for _, _, C0, D in self.batches]

    def eigh(self, stacks):
        """``(omega^2[point, mode], Y[point, row, mode])``: the lowest ``m``
        eigenpairs of ``C0 + Omega^2 D`` from its blocks ``stacks``
        (:meth:`matrices`) at each rotor speed, ascending (``Y`` a
        transposed view of the merged ``[point, mode, row]``)."""
        k, cols = stacks[0].shape[0], self.columns
        W = np.empty((k, cols[-1]))
        V = np.zeros((k, cols[-1], self.n))                  # the candidates' vectors as rows
        # imported here: Numba (~0.4 s to import) is loaded only where a
        # rotating blade is solved, not by every command that imports this module
        from twbgen import small_eigh
        for (ids, _, _, _), C in zip(self.batches, stacks):
            w2, Y = small_eigh.eigh(C)
            for j, i in enumerate(ids):
                a, b = cols[i], cols[i + 1]
                W[:, a:b] = w2[:, j, :b - a]
                V[:, a:b, self.rows[i]] = Y[:, j, :, :b - a].transpose(0, 2, 1)
        order = np.argsort(W, axis=1, kind="stable")[:, :self.m]
        point = np.arange(k)[:, None]
        return W[point, order], V[point, order].transpose(0, 2, 1)


class _StandardForm(NamedTuple):
    """A rotating blade's modal problem in standard form
    (:meth:`AeroelasticModel._standard_form`): ``C(Omega) = C0 + Omega^2 D``
    with ``Phi = L^-T Y``, the ``m`` reference modes at rest, and the
    uncoupled field groups' :class:`_FieldBlocks` (``None``: one group)."""
    LinvT: np.ndarray
    C0: np.ndarray
    D: np.ndarray
    reference: np.ndarray
    m: int
    blocks: object

    def matrices(self, omegas):
        """The stacked symmetric matrices the modal solve takes at rotor
        speeds ``omegas``: ``[C(Omega)[point]]``, or the groups' blocks
        (:meth:`_FieldBlocks.matrices`)."""
        om2 = np.asarray(omegas, dtype=float) ** 2
        if self.blocks is not None:
            return self.blocks.matrices(om2)
        return [self.C0 + om2[:, None, None] * self.D]


#: :meth:`AeroelasticModel._linear_adds` by strip layout (index plans, read only).
_ADDS_PLANS = {}


def _leading_points(space, k):
    """The workspace (:meth:`AeroelasticModel._new_workspace`) of the
    first ``k`` points of a larger one: every buffer and view cut to its
    first ``k`` rows (the same strides, so the same operations as in new
    buffers for ``k`` points)."""
    flat, linear, adds, ops = space
    adds = [(target[:k], source[:k], factor, None if scratch is None else scratch[:k])
            for target, source, factor, scratch in adds]
    return flat[:k], linear[:k], adds, {name: op[:k] for name, op in ops.items()}


class AeroelasticModel:
    """A case's aeroelastic model, prepared for operating points along ``vary``
    (``None``: the case's own point only, e.g. a time response).

    ``route``, ``modes`` and ``compressible`` as in
    :func:`twbgen.aeroelastic.build_system`."""

    def __init__(self, case, vary=None, route="modal", modes=None, compressible=None):
        if route not in ROUTES:
            raise CaseError(f"--route: expected one of {ROUTES}, got {route!r}")
        if vary is not None and vary not in VARY_KEYS:
            raise CaseError(f"--vary: must be one of {', '.join(VARY_KEYS)}, got {vary!r}")
        self.case, self.vary, self.route = case, vary, route
        self.modes = int(modes or case.solver.modes)
        self.compressible = None if compressible is None else np.asarray(compressible, bool)
        self.rotating = is_rotating(case, vary)
        op = case.operating
        self.base = {"speed": float(op.speed), "omega": float(op.omega), "inflow": float(op.inflow)}
        if vary == "omega":
            self.fixed = None
            self.at_rest, self.spun = _rest_and_spun(case)
            ref = self.at_rest
        else:
            self.fixed = structural_model(case)
            ref = self.fixed
        self.length, self.z, self.w = ref.length, ref.z, ref.w
        self.N, self.fields, self.basis_kind = ref.trial_functions, ref.fields, ref.basis
        self.size = ref.M.shape[0]
        self.iv, self.ip = self.fields.index("v0"), self.fields.index("phi")
        self._aero_rows = np.concatenate([self.iv * self.N + np.arange(self.N),
                                          self.ip * self.N + np.arange(self.N)])
        self._all_rows_aero = np.array_equal(self._aero_rows, np.arange(self.size))    # v0, phi only
        # strip data that do not depend on the operating point
        aero = case.aero
        eta = self.z / self.length
        self.sweep = math.radians(aero.sweep_deg)
        if aero.model == "none":
            self.b_q = np.ones_like(self.z)
        else:
            self.b_q = np.asarray(case.semi_chord_at(eta), dtype=float) * np.ones_like(self.z)
        self.a_q = offsets_at(case, eta)
        self.aspect_ratio = case.aspect_ratio() if aero.model != "none" else None
        self.B_aero = np.stack([ref.B[self.iv, :2], ref.B[self.ip, :2]])   # lag fields take phi's functions
        # modal basis and projected structure when the structure is fixed
        self.shapes = self.projected = None
        # (omega^2, Phi) of the fixed structure, the first ``modes``
        self.fixed_modes = structural_modes(self.fixed, self.modes) \
            if self.fixed is not None and route == "modal" else None
        if self.fixed is not None and route == "modal":
            self.shapes = self.fixed_modes[1]
            self.projected = tuple(self.shapes.T @ X @ self.shapes
                                   for X in (self.fixed.M, self.fixed.G, self.fixed.K))
        self._blocks = None      # whether the lag mass is block diagonal (decided at the first point)
        # built on first use: the rotating blade's standard-form modal problem,
        # the flat strip layout and its adds, the lag Gram matrix's inverse
        self._slices = self._standard = self._adds = self._gram_inv = None
        self._workspaces = {}      # the strip sums' buffers, by number of points (:meth:`_sums_workspace`)
        self._eyes = {}            # identity matrices by order (:meth:`_identity`)
        self.affine = self.strips = None
        if aero.model == "wagner" and not self.rotating and self.fixed is not None:
            self.affine = self._speed_affine(max(1.0, abs(self.base["speed"])))
        elif aero.model == "wagner" and self.rotating:
            self.strips = self._strip_polynomials()

    # -- operating points ----------------------------------------------------
    def point(self, value):
        """Operating point ``{speed, omega, inflow}`` at ``vary = value``
        (``mach`` is converted with ``aero.speed_of_sound``, as the case does)."""
        p = dict(self.base)
        if self.vary == "mach":
            p["speed"] = float(value) * self.case.aero.speed_of_sound
        elif self.vary is not None:
            p[self.vary] = float(value)
        return p

    def structure_at(self, omega=None):
        """Structural operators at rotor speed ``omega`` (the prepared ones
        when the rotor speed does not vary)."""
        if self.fixed is not None:
            return self.fixed
        return self.at_rest.at_omega(float(self.base["omega"] if omega is None else omega), self.spun)

    def flow(self, speed, omega, inflow):
        """Relative speed and Mach number at the quadrature points (4-80, 5-35)."""
        if self.rotating:
            U = aero_ops.relative_speed(self.z, inflow=inflow, omega=omega, hub_radius=self.case.operating.hub_radius)
        else:
            U = np.full(self.z.shape, speed)
        return U, U / self.case.aero.speed_of_sound

    def switch_mask(self, value):
        """Quadrature points and whether their local Mach number exceeds
        ``aero.mach_switch`` at ``vary = value`` (the mixed model's
        compressible region there; :func:`twbgen.flutter.switch_mask`)."""
        p = self.point(value)
        _, mach = self.flow(p["speed"], p["omega"], p["inflow"])
        from twbgen.aero.validity import compressible_mask
        return self.z, compressible_mask(self.case, self.z, mach)

    # -- aerodynamic operators --------------------------------------------------
    def aero_at(self, U, mach, point):
        """Aerodynamic operators (v0, phi blocks only) at flow ``U, mach``;
        the logic of :func:`twbgen.aeroelastic.aero_operators`."""
        aero = self.case.aero
        model = aero.model
        from twbgen.aeroelastic import indicial_strips
        mach, comp = indicial_strips(self.case, self.z, mach, self.compressible)
        if model == "none":
            cl = np.zeros_like(self.z)
        else:
            cl = lift_slope_mod.strip_lift_slopes(aero.lift_slope, mach, comp, self.aspect_ratio, self.sweep)
        ops = aero_ops.assemble(model, self.basis_kind, self.N, self.length, self.z, self.w, self.b_q, U, mach,
                                self.a_q, cl, sweep=self.sweep, density=aero.density,
                                mach_switch=aero.mach_switch, B=self.B_aero,
                                compressible=comp if model == "mixed" else None,
                                indicial_functions=aero.indicial_functions)
        return ops, mach, comp

    _OPERATORS = ("Ma", "Ca", "Ka", "G", "S2", "S1", "S0", "Lam")

    def _strip_polynomials(self):
        """Per-strip pieces of the Wagner operators of a rotating blade:
        the loads of strip p are ``T0_p + U_p T1_p + U_p^2 T2_p`` (the
        coefficients' powers of U, ``SPEED_POWER``) and ``U_p^2 = inflow^2 +
        Omega^2 r_p^2``, ``r_p = R0 + z_p``, so that

            ops(Omega, inflow) = sum_p T0_p + sum_p U_p T1_p + inflow^2 sum_p T2_p + Omega^2 sum_p r_p^2 T2_p

        is one matrix-vector product in the strips plus fixed matrices.  The
        sums are the operators' parts by power of U (weights ``w`` and
        ``w r^2``), the U-linear pieces each strip's share of the U^1 part:
        ``T1`` holds the blocks that are no constant multiple of another,
        ``sources[block] = (column block of T1, factor)`` every block
        (``aero_quadrature.distinct_shares_by_point``)."""
        aero = self.case.aero
        P, N = self.z.size, self.N
        r = self.case.operating.hub_radius + self.z
        cl = self._wagner_lift_slopes()
        from twbgen_generated import aero_wagner
        # the coefficients at U = 1, once for the three sums and the shares
        # (the weights enter only the sums)
        c = aero_wagner.coefficients_at_points(self.w, aero.density, self.b_q, np.ones(P), self.a_q, cl,
                                               math.sin(self.sweep), math.cos(self.sweep))
        B = aero_ops._field_basis(self.B_aero, self.basis_kind, N, self.z, self.length)
        shapes = aero_ops.operator_shapes(N, len(aero_wagner.LAGS))
        active = np.ones(P, bool)
        # the U^0 and U^2 sums with the weights w, the U^2 sum with w r^2: one quadrature
        T0, T2, T2r = aero_wagner.flat_sums_by_speed_power(c, B, (self.w, self.w * r * r), active, 0,
                                                            ((0, 0), (2, 0), (2, 1)), shapes)
        c = np.where((aero_wagner.SPEED_POWER == 1)[:, None], c, 0.0)
        # the U-linear shares of the blocks that are no constant multiple of
        # another (Jones's two lag fields: ``repeated_blocks``) only
        used, T1, sources = aero_wagner.distinct_shares_by_point(c, B, self.w, active, 0, shapes)
        gram = (B[2, 0] * self.w) @ B[2, 0].T
        template = aero_ops.operators_from_flat(T0, N, tuple(f"wagner.{n}" for n in aero_wagner.LAGS),
                                                aero_ops.lag_gram(gram, len(aero_wagner.LAGS)), np.zeros(P, bool))
        # Where the pieces go, so that the per-point sums are dense slices
        # (scattered column adds cost more than the products): the U^2 parts
        # operator by operator, the U-linear shares block by block (each N*N
        # run of ``used`` is one block of one operator, row-major)
        # (index bookkeeping on Python ints: a dozen blocks)
        starts = list(itertools.accumulate((rows * cols for rows, cols in shapes), initial=0))
        filled = np.logical_or.reduceat((T2 != 0.0) | (T2r != 0.0), starts[:-1]).tolist()
        square = [slice(a, b) for a, b, f in zip(starts[:-1], starts[1:], filled) if f]
        blocks = []
        for first in used[::N * N].tolist():
            k = bisect.bisect_right(starts, first) - 1
            blocks.append((self._OPERATORS[k], *divmod(first - starts[k], shapes[k][1])))
        return {"shapes": shapes, "T0": T0, "T1": np.ascontiguousarray(T1), "blocks": blocks, "sources": sources,
                "square": [(sl, T2[sl].copy(), T2r[sl].copy()) for sl in square], "template": template}

    def _strip_operators(self, pieces, omega, inflow, U):
        """Wagner operators of a rotating blade from the strip pieces."""
        flat = self._strip_sums(pieces, np.array([omega]), np.array([inflow]), np.asarray(U)[None])[0]
        values = {k: flat[a:b].reshape(shape) for k, (a, b, shape) in zip(self._OPERATORS, self._strip_slices(pieces))}
        # the template's lag Gram matrices E = I (x) Gram (built with it by
        # _strip_polynomials from the lag fields' trial functions and w)
        return replace(pieces["template"], compressible=np.zeros(self.z.size, bool), **values)

    def _reduce(self, ops, struct, shapes):
        """Structural matrices and aerodynamic operators on the route's
        coordinates: modal (``shapes``), or the full Galerkin vector."""
        if self.route == "modal":
            P = shapes[self._aero_rows]          # the v0, phi rows of the modes
            ops = replace(ops, Ma=P.T @ ops.Ma @ P, Ca=P.T @ ops.Ca @ P, Ka=P.T @ ops.Ka @ P,
                          G=P.T @ ops.G, S2=ops.S2 @ P, S1=ops.S1 @ P, S0=ops.S0 @ P)
            if shapes is self.shapes:
                Ms, Gs, Ks = self.projected
            else:
                Ms, Gs, Ks = (shapes.T @ X @ shapes for X in (struct.M, struct.G, struct.K))
            return ops, (Ms, Gs, Ks), shapes
        ops = ops.embed(self.size, self.iv * self.N, self.ip * self.N)
        return ops, (struct.M, struct.G, struct.K), np.eye(self.size)

    def _direct(self, point):
        """State matrix and its parts by direct evaluation at ``point``."""
        struct = self.structure_at(point["omega"])
        shapes = self.shapes
        if self.route == "modal" and shapes is None:
            shapes = self._rotating_modes([point["omega"]])[0]
        U, mach = self.flow(point["speed"], point["omega"], point["inflow"])
        if self.strips is not None:
            ops, comp = self._strip_operators(self.strips, point["omega"], point["inflow"], U), None
        else:
            ops, mach, comp = self.aero_at(U, mach, point)
        comp = ops.compressible if comp is None else comp
        ops, (Ms, Gs, Ks), basis = self._reduce(ops, struct, shapes)
        return ops, (Ms, Gs, Ks), basis, struct, U, mach, comp

    def _wagner_lift_slopes(self):
        """The strips' lift slopes at M = 0, as on every Wagner strip (3-29):
        a strip's slope depends on it only through its Mach number, so one
        value (:func:`~twbgen.aero.lift_slope.lift_slope` at M = 0, the same
        operations as on an array of zeros) for all."""
        slope = lift_slope_mod.lift_slope(self.case.aero.lift_slope, 0.0, self.aspect_ratio, self.sweep)
        return np.full(self.z.size, float(slope))

    def _wagner_parts(self, weights=None, powers=aero_ops.SPEED_POWERS, cl=None, coefficients=None):
        """The Wagner operators split by power of the flow speed
        (:func:`twbgen.aero.operators.wagner_by_speed_power`) on the prepared
        strips (``cl``: their lift slopes, :meth:`_wagner_lift_slopes`;
        ``coefficients``: the kernel's coefficients at U = 1, if computed)."""
        cl = self._wagner_lift_slopes() if cl is None else cl
        return aero_ops.wagner_by_speed_power(self.basis_kind, self.N, self.length, self.z, self.w, self.b_q,
                                              self.a_q, cl, sweep=self.sweep, density=self.case.aero.density,
                                              B=self.B_aero, weights=weights, powers=powers,
                                              coefficients=coefficients)

    def _speed_affine(self, U_ref):
        """Pieces ``A0, A1, A2`` of ``A(U) = A0 + s A1 + s^2 A2``, ``s = U / U_ref``,
        from the operators' parts by power of U (exact, one quadrature), or
        ``None`` if the left-hand side of the pencil would depend on U.

        The pencil of :meth:`AeroOperators.pencil` on the route's coordinates
        (:meth:`_reduce`), its sides filled directly: the U^0 part with the
        structure and the kinematic identity, the U^d parts (d > 0) alone and
        scaled by ``U_ref^d``; one factorization for the three."""
        parts = self._wagner_parts()
        if any(ops.Ma.any() or ops.S2.any() for ops in parts[1:]):
            return None      # a U-dependent left-hand side: no affine split
        if self.route == "modal":
            shapes, (Ms, Gs, Ks) = self.shapes, self.projected
        else:       # the Galerkin vector: the v0, phi rows of the identity embed the operators
            shapes, (Ms, Gs, Ks) = np.eye(self.size), (self.fixed.M, self.fixed.G, self.fixed.K)
        P = shapes[self._aero_rows]               # the v0, phi rows of the coordinates
        PT = P.T
        n, nl = Ms.shape[0], parts[0].n_lag
        size = 2 * n + nl
        eye = np.eye(n)
        lhs = np.zeros((size, size), order="F")    # Fortran order: LAPACK solves in place
        lhs[:n, :n] = eye
        lhs[n:2 * n, n:2 * n] = Ms + PT @ parts[0].Ma @ P
        lhs[2 * n:, n:2 * n] = -(parts[0].S2 @ P)
        lhs[2 * n:, 2 * n:] = parts[0].E
        sides = np.zeros((size, len(parts) * size), order="F")
        rhs = np.zeros((size, size))
        for d, ops in enumerate(parts):
            Ka, Ca = PT @ ops.Ka @ P, PT @ ops.Ca @ P
            if d == 0:
                rhs[:n, n:2 * n] = eye             # the kinematic identity belongs to the U^0 part
                Ka, Ca = Ks + Ka, Gs + Ca
            rhs[n:2 * n, :n] = -Ka
            rhs[n:2 * n, n:2 * n] = -Ca
            rhs[n:2 * n, 2 * n:] = PT @ ops.G
            rhs[2 * n:, :n] = ops.S0 @ P
            rhs[2 * n:, n:2 * n] = ops.S1 @ P
            rhs[2 * n:, 2 * n:] = -ops.Lam
            block = sides[:, d * size:(d + 1) * size]
            if d == 0:
                block[:] = rhs
                rhs[:n, n:2 * n] = 0.0
            else:
                np.multiply(U_ref ** d, rhs, out=block)
        pieces = _solve_in_place(lhs, sides)
        return U_ref, [np.ascontiguousarray(pieces[:, d * size:(d + 1) * size]) for d in range(len(parts))]

    # -- systems ------------------------------------------------------------------
    def state_matrices(self, values):
        """The state matrices ``A[point]`` at ``vary = values`` (the same
        matrices as :meth:`system`; with the speed-affine split all of them at
        once)."""
        return self.states_and_first_basis(values)[0]

    def states_and_first_basis(self, values):
        """:meth:`state_matrices` at ``values`` and :meth:`basis` at
        ``values[0]``, the latter from the same evaluation: a rotor-speed
        sweep's modes there are the ones the state matrices are built on
        (one stacked ``eigh``, the same LAPACK call per matrix as for one
        point, so the same bits), not solved again."""
        if self.affine is not None and self.vary in ("speed", "mach"):
            # the speeds of :meth:`point`, all points at once
            U_ref, (A0, A1, A2) = self.affine
            values = np.asarray(values, dtype=float)
            speeds = values * self.case.aero.speed_of_sound if self.vary == "mach" else values
            s = speeds / U_ref
            # A0 + s A1 + s^2 A2, added in that order, in place
            A = np.multiply(s[:, None, None], A1)
            A += A0
            A += np.multiply((s * s)[:, None, None], A2, out=np.empty_like(A))
            if not np.isfinite(A).all():
                raise NumericalError("aeroelastic state matrix contains NaN or inf")
            return A, self.basis()
        points = [self.point(v) for v in values]
        if self.strips is not None and self.route == "modal" and points:
            A, shapes = self._rotating_states(points)
            return A, shapes[0]
        matrices, basis = [], None
        for p in points:
            system = self.system_at(**p)
            matrices.append(system.A)
            basis = system.basis if basis is None else basis
        return np.stack(matrices), basis

    def _rotating_modes(self, omegas, with_values=False):
        """The first ``modes`` mass-normalised modes of the blade at each rotor
        speed, ``shapes[point, :, mode]``.  ``M`` does not depend on Omega and
        ``K = K0 + Omega^2 dK`` (:meth:`StructuralModel.at_omega`), so the
        generalized problem is reduced to standard form once, ``C(Omega) =
        L^-1 K L^-T`` with ``M = L L^T``, and all rotor speeds are solved by
        one stacked symmetric eigen-solve, ``Phi = L^-T Y``.  When the fields
        fall into groups that neither ``C0`` nor ``D`` couples (the NREL
        5-MW blade's v0 and phi: only the gyroscopic ``G`` couples them),
        the groups' blocks are solved instead and their lowest modes merged
        (:class:`_FieldBlocks`, ties between groups in field order); with
        one group, the full solve.  An eigenvector's sign is arbitrary; each
        mode's is set against the modes at rest (its largest component in
        them positive), so that the modal coordinates of neighbouring rotor
        speeds correlate (the tracking compares them).  ``with_values``:
        ``(omega^2[point, mode], shapes)``."""
        if self._standard is None:
            self._standard = self._standard_form()
        LinvT, _, _, reference, m, blocks = self._standard
        stacks = self._standard.matrices(omegas)
        if not all(np.isfinite(C).all() for C in stacks):
            raise NumericalError(f"structural stiffness contains NaN or inf at omega = {omegas}")
        try:
            if blocks is not None:
                w2, Y = blocks.eigh(stacks)
            else:
                w2, Y = np.linalg.eigh(stacks[0])
                w2, Y = w2[:, :m], Y[:, :, :m]
        except np.linalg.LinAlgError as exc:
            raise NumericalError(f"structural eigen-solver failed: {exc}") from exc
        overlap = np.matmul(reference.T, Y)                  # [point, reference mode, mode]
        pick = overlap[np.arange(Y.shape[0])[:, None], np.abs(overlap).argmax(axis=1), np.arange(m)]
        Y = Y * np.where(pick < 0.0, -1.0, 1.0)[:, None, :]
        if with_values:
            return w2, np.matmul(LinvT, Y)
        return np.matmul(LinvT, Y)

    def _standard_form(self):
        """The :class:`_StandardForm` ``(L^-T, C0, D, reference, m, blocks)`` of :meth:`_rotating_modes`:
        ``C0 = L^-1 K0 L^-T`` and ``D = L^-1 dK L^-T`` (symmetrized), the
        first ``m`` modes at rest in standard form (``reference``, each with
        its largest component positive) and the :class:`_FieldBlocks` of the
        uncoupled field groups (``None``: one group, the full solve)."""
        M, K0 = self.at_rest.M, self.at_rest.K
        try:
            L = np.linalg.cholesky(M)
        except np.linalg.LinAlgError as exc:
            raise NumericalError(f"structural eigen-solver failed: the mass matrix is not positive definite"
                                 f"{conditioning_hint(self.at_rest.basis, self.at_rest.trial_functions)}") from exc
        Linv = _lower_inverse(L)
        C0, D = (Linv @ X @ Linv.T for X in (K0, self.spun.K - K0))
        m = min(self.modes, M.shape[0])
        C0s, Ds = 0.5 * (C0 + C0.T), 0.5 * (D + D.T)
        groups = _field_groups(C0s, Ds, len(self.fields), self.N)
        blocks = _FieldBlocks(groups, C0s, Ds, m) if len(groups) > 1 else None
        if blocks is None:
            reference = np.linalg.eigh(C0)[1][:, :m]
        else:
            reference = blocks.eigh(blocks.matrices(np.zeros(1)))[1][0]
        reference *= np.where(reference[np.abs(reference).argmax(axis=0), np.arange(m)] < 0.0, -1.0, 1.0)
        return _StandardForm(Linv.T, C0s, Ds, reference, m, blocks)

    def _rotating_states(self, points):
        """``(A[point], shapes[point])``: state matrices and modal bases along
        a rotor-speed or inflow sweep on the modal route with the Wagner strip
        pieces (whose lag mass is block diagonal by construction): the
        operations of :meth:`_strip_operators`, :meth:`_reduce` and
        :func:`state_matrix` on the modes of :meth:`_rotating_modes`, all
        points at once (stacked ``eigh``, ``matmul`` and ``inv``, the same
        per-point LAPACK/BLAS calls as for one point; the strip speeds of
        all points in one matrix product, whose rows may differ from a
        single point's by round-off: BLAS forwards a one-row product to its
        matrix-vector kernel); the sums in buffers kept per number of points
        (:meth:`_sums_workspace`), the projections by
        :meth:`_modal_strip_operators`, the solve by
        :meth:`_stacked_state_matrices`.

        The modes are M-orthonormal and ``K``-orthogonal, so the projected
        structure is ``Ms = I`` and ``Ks = diag(omega^2)`` (the eigenvalues
        of the stacked solve; the projections give them to round-off) and
        only the gyroscopic ``G`` is projected."""
        pieces = self.strips
        k = len(points)
        omegas = [p["omega"] for p in points]
        inflows = [p["inflow"] for p in points]
        om_, in_ = np.asarray(omegas, dtype=float)[:, None], np.asarray(inflows, dtype=float)[:, None]
        if self.fixed is not None:
            shapes = np.broadcast_to(self.shapes, (k,) + self.shapes.shape)
            Ms, Gs, Ks = self.projected          # the same at every point (broadcast in the sums)
        else:
            w2, shapes = self._rotating_modes(omegas, with_values=True)
            om = om_[:, :, None]
            m = shapes.shape[2]
            Gs = om * np.matmul(np.matmul(shapes.transpose(0, 2, 1), self.spun.G), shapes)
            Ms = self._identity(m)
            Ks = np.zeros((k, m, m))
            Ks.reshape(k, m * m)[:, ::m + 1] = w2       # the diagonals
        # the strip speeds of every point, and the operators' sums into a
        # buffer kept between calls
        U = aero_ops.relative_speed(self.z[None, :], inflow=in_, omega=om_, hub_radius=self.case.operating.hub_radius)
        workspace = self._sums_workspace(pieces, k)
        self._strip_sums(pieces, om_[:, 0], in_[:, 0], U, workspace)
        P = shapes if self._all_rows_aero else shapes[:, self._aero_rows]
        A = self._stacked_state_matrices(Ms, Gs, Ks, *self._modal_strip_operators(workspace[3], P))
        if not np.isfinite(A).all():
            raise NumericalError("aeroelastic state matrix contains NaN or inf")
        return A, shapes

    def _modal_strip_operators(self, ops, P):
        """The strip operators ``ops[name][point]`` (views of the flat sums,
        :meth:`_new_workspace`) on the modes ``P[point, v0/phi row, mode]``
        (:meth:`_reduce`), laid out as :meth:`_stacked_state_matrices` uses
        them: ``KCM = P^T [Ka P, Ca P, Ma P]`` (the right projections written
        side by side, so that one left product per point does the three),
        ``Ga = P^T G``, ``S2 P``, and ``lag = [S0 P, S1 P, -Lam]`` (the lag
        rows' constant part, written in place: the strided adds into the lag
        rows' product cost more than the products).  The same products,
        matrix by matrix, as :meth:`_reduce`'s."""
        k, rows, m = P.shape
        nl = ops["Lam"].shape[1]
        right = np.empty((k, rows, 3 * m))
        for j, name in enumerate(("Ka", "Ca", "Ma")):
            np.matmul(ops[name], P, out=right[:, :, j * m:(j + 1) * m])
        PT = P.transpose(0, 2, 1)
        lag = np.empty((k, nl, 2 * m + nl))
        np.matmul(ops["S0"], P, out=lag[:, :, :m])
        np.matmul(ops["S1"], P, out=lag[:, :, m:2 * m])
        np.negative(ops["Lam"], out=lag[:, :, 2 * m:])
        return np.matmul(PT, right), np.matmul(PT, ops["G"]), np.matmul(ops["S2"], P), lag

    def _stacked_state_matrices(self, Ms, Gs, Ks, KCM, Ga, S2P, lag):
        """:func:`state_matrix` at every point at once from the modal
        structure (``Ms, Gs, Ks`` per point or, a fixed structure, one for
        all, broadcast) and the strip operators of
        :meth:`_modal_strip_operators` (``lag`` is overwritten).

        ``Mt = Ms + Ma`` is inverted (a stacked ``n x n`` ``inv``) and
        multiplied instead of a stacked ``solve`` with its ``2n + nl``
        right-hand sides (measured about half the time for 41 points of
        8 modes).  On mass-normalised modes ``Mt = I + Ma`` is well
        conditioned -- the air's apparent mass is small beside the
        structure's: ``cond(Mt) <= 1.06`` along the NREL 5-MW sweeps, 1.01 on
        the Table 4-8 blade -- so the two agree to round-off."""
        k, n = KCM.shape[0], KCM.shape[1]
        nl, N = lag.shape[1], self.N
        A = np.zeros((k, 2 * n + nl, 2 * n + nl))
        A[:, :n, n:2 * n] = self._identity(n)
        rhs = np.empty((k, n, 2 * n + nl))
        np.negative(Ks + KCM[:, :, :n], out=rhs[:, :, :n])
        np.negative(Gs + KCM[:, :, n:2 * n], out=rhs[:, :, n:2 * n])
        rhs[:, :, 2 * n:] = Ga
        np.matmul(np.linalg.inv(Ms + KCM[:, :, 2 * n:]), rhs, out=A[:, n:2 * n])
        if nl:
            lag += np.matmul(S2P, A[:, n:2 * n])          # [S0, S1, -Lam] + S2 A_q'
            # Gram^-1 field by field (12 x 12: the Kronecker product I (x)
            # Gram^-1 as one 24 x 24 product per point was measured slower)
            A[:, 2 * n:] = np.matmul(self._gram_inverse(), lag.reshape(k, nl // N, N, -1)).reshape(k, nl, -1)
        return A

    def _sums_workspace(self, pieces, k):
        """:meth:`_new_workspace` for :meth:`_strip_sums` at ``k`` points,
        reused between calls of :meth:`_rotating_states` (nothing they hold
        outlives a call; they are overwritten): the flat sums, the U-linear
        product ``U @ T1`` and the adds of :meth:`_linear_adds` bound to them
        as views (a single point's sums are a few small adds: binding their
        views once saves more than the adds cost).  Per model, for the last
        few numbers of points (a sweep's grid and its refinement's single
        points); fewer points than a workspace kept has are its leading
        points (:func:`_leading_points`: the refinement's single points take
        the grid's first row, not new buffers and views).  A model is not for
        concurrent use by several threads (each sweep, and each point of
        ``twbgen sweep``, builds its own)."""
        spaces = self._workspaces
        space = spaces.pop(k, None)
        if space is None:
            larger = next((n for n in reversed(spaces) if n > k), None)
            space = self._new_workspace(pieces, k) if larger is None else _leading_points(spaces[larger], k)
            while len(spaces) >= 4:
                spaces.pop(next(iter(spaces)))
        spaces[k] = space           # the most recently used last
        return space

    def _new_workspace(self, pieces, k):
        """``(flat, linear, adds, ops)`` at ``k`` points: the flat sums, the
        U-linear product ``U @ T1`` (its distinct blocks), the adds of
        :meth:`_linear_adds` as ``(target, source, factor, scratch)``, views
        of them and a buffer for ``factor * source`` where the factor is not 1,
        and the operators as ``[point, rows, cols]`` views of the sums."""
        flat, linear = np.empty((k, pieces["T0"].size)), np.empty((k, pieces["T1"].shape[1]))
        N, adds = self.N, []
        for (a, b), grid, (rows, cols), columns, factor in self._linear_adds(pieces):
            target = flat[:, a:b].reshape((k,) + grid)[:, rows, :, cols, :]
            source = linear[:, columns].reshape(k, rows.stop - rows.start, cols.stop - cols.start, N, N)
            source = source.transpose(0, 1, 3, 2, 4)
            adds.append((target, source, factor, None if factor == 1.0 else np.empty(source.shape)))
        ops = {name: flat[:, a:b].reshape((k,) + tuple(shape))
               for name, (a, b, shape) in zip(self._OPERATORS, self._strip_slices(pieces))}
        return flat, linear, adds, ops

    def _identity(self, n):
        """``np.eye(n)``, kept (read only) for the single points of a refinement."""
        eye = self._eyes.get(n)
        if eye is None:
            eye = self._eyes[n] = np.eye(n)
            eye.flags.writeable = False
        return eye

    def _gram_inverse(self):
        """Inverse of the lag fields' Gram matrix (one per field, the same for all)."""
        if self._gram_inv is None:
            self._gram_inv = np.linalg.inv(self.strips["template"].E[:self.N, :self.N])
        return self._gram_inv

    def _strip_sums(self, pieces, omegas, inflows, U, workspace=None):
        """The flat operators ``[point, entry]`` of :meth:`_strip_polynomials`
        at rotor speeds ``omegas``, inflows ``inflows`` and strip speeds
        ``U[point, strip]``: ``T0 + inflow^2 T2 + Omega^2 T2r + U T1``, in new
        arrays or in ``workspace`` (:meth:`_sums_workspace`)."""
        k = len(omegas)
        flat, linear, adds, _ = self._new_workspace(pieces, k) if workspace is None else workspace
        flat[:] = pieces["T0"]
        in2, om2 = (np.asarray(inflows, dtype=float) ** 2)[:, None], (np.asarray(omegas, dtype=float) ** 2)[:, None]
        for sl, T2, T2r in pieces["square"]:
            flat[:, sl] += in2 * T2 + om2 * T2r
        np.matmul(U, pieces["T1"], out=linear)
        for target, source, factor, scratch in adds:
            if scratch is None:
                target += source
            else:
                target += np.multiply(source, factor, out=scratch)
        return flat

    def _linear_adds(self, pieces):
        """Where :meth:`_strip_sums` adds the U-linear blocks (``pieces["blocks"]``,
        each ``factor`` times an N x N run of ``T1``'s columns,
        ``pieces["sources"]``): per operator and factor, a grid of block
        rows and columns that consecutive blocks of ``T1`` fill row by row is
        one add (``(start, stop)`` of the operator in the flat pieces, its
        shape as ``(block rows, N, block columns, N)``, the grid's row and
        column slices, ``T1``'s columns, the factor), other blocks one add
        each.  The same element-wise additions as one add per block.  Index
        bookkeeping of the strip layout only (blocks, sources, shapes, N):
        kept per layout (:data:`_ADDS_PLANS`), so that another model of the
        same layout (the next sweep of a blade) does not plan them again."""
        if self._adds is None:
            key = (tuple(pieces["blocks"]), tuple(tuple(source) for source in pieces["sources"]),
                   tuple(tuple(int(x) for x in shape) for shape in pieces["shapes"]), self.N)
            adds = _ADDS_PLANS.get(key)
            if adds is None:
                adds = _ADDS_PLANS[key] = self._plan_linear_adds(pieces)
            self._adds = adds
        return self._adds

    def _plan_linear_adds(self, pieces):
        """The adds of :meth:`_linear_adds` for the layout of ``pieces`` (not kept)."""
        N, adds, i = self.N, [], 0
        spans = {name: span for name, span in zip(self._OPERATORS, self._strip_slices(pieces))}
        blocks, sources = pieces["blocks"], pieces["sources"]
        while i < len(blocks):
            name = blocks[i][0]
            j = i
            while j < len(blocks) and blocks[j][0] == name:
                j += 1
            a, b, shape = spans[name]
            grid = (shape[0] // N, N, shape[1] // N, N)
            for factor in dict.fromkeys(f for _, f in sources[i:j]):
                run = [n for n in range(i, j) if sources[n][1] == factor]
                adds.extend(self._block_grid_adds((a, b), grid, [blocks[n] for n in run],
                                                  [sources[n][0] for n in run], factor))
            i = j
        return adds

    def _block_grid_adds(self, span, grid, blocks, columns, factor):
        """The adds of :meth:`_linear_adds` for one operator's ``blocks``
        with one ``factor``, from the column blocks ``columns`` of ``T1``:
        one add where they fill a grid row by row from consecutive column
        blocks, else one per block."""
        N = self.N
        cells = [(row // N, col // N) for _, row, col in blocks]
        rows = sorted({r for r, _ in cells})
        cols = sorted({c for _, c in cells})
        if cells == [(r, c) for r in rows for c in cols] and rows == list(range(rows[0], rows[-1] + 1)) \
                and cols == list(range(cols[0], cols[-1] + 1)) \
                and columns == list(range(columns[0], columns[0] + len(columns))):
            return [(span, grid, (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1)),
                     slice(columns[0] * N * N, (columns[-1] + 1) * N * N), factor)]
        return [(span, grid, (slice(r, r + 1), slice(c, c + 1)), slice(d * N * N, (d + 1) * N * N), factor)
                for (r, c), d in zip(cells, columns)]

    def _strip_slices(self, pieces):
        """``(start, stop, shape)`` of each operator in the flat strip pieces."""
        if self._slices is None:
            slices, start = [], 0
            for rows, cols in pieces["shapes"]:
                size = int(rows) * int(cols)
                slices.append((start, start + size, (rows, cols)))
                start += size
            self._slices = slices
        return self._slices

    def state_size(self):
        """Order of the state matrices where it is known without building
        one (the speed-affine split, the rotating strip pieces), else None."""
        if self.affine is not None:
            return self.affine[1][0].shape[0]
        if self.strips is not None and self.route == "modal":
            n = min(self.modes, self.size)
            return 2 * n + self.N * len(self.strips["template"].lag_names)
        return None

    def basis(self, value=None):
        """The route's coordinates at ``vary = value`` without the system
        around them: the modal basis (the structure's modes there) or, on
        the Galerkin route, the identity; ``basis.shape[1]`` is the number
        of structural unknowns of the state (what :meth:`system` would give
        as ``basis``)."""
        if self.route != "modal":
            return np.eye(self.size)
        if self.shapes is not None:
            return self.shapes
        p = self.base if value is None else self.point(value)
        return self._rotating_modes([p["omega"]])[0]

    def system(self, value=None):
        """The system at ``vary = value`` (the case's own point if ``value`` is None)."""
        return self.system_at(**(self.base if value is None else self.point(value)))

    def system_at(self, speed=None, omega=None, inflow=None, mach=None):
        """The :class:`~twbgen.aeroelastic.AeroelasticSystem` at an explicit
        operating point (unspecified entries: the case's; ``mach`` instead of
        ``speed`` means ``speed = mach * aero.speed_of_sound``)."""
        if mach is not None:
            if speed is not None:
                raise CaseError("operating point: give speed or mach, not both")
            speed = float(mach) * self.case.aero.speed_of_sound
        point = {"speed": self.base["speed"] if speed is None else float(speed),
                 "omega": self.base["omega"] if omega is None else float(omega),
                 "inflow": self.base["inflow"] if inflow is None else float(inflow)}
        if self.strips is not None and self.route == "modal":
            # the operations of state_matrices, so that both give the same matrices bit for bit
            A, shapes = self._rotating_states([point])
            A, basis = A[0], shapes[0]
            n = basis.shape[1]
            U, mach = self.flow(point["speed"], point["omega"], point["inflow"])
            comp = np.zeros(self.z.size, bool)
            struct = self.structure_at(point["omega"])
        elif self.affine is not None and point["omega"] == self.base["omega"]:
            U_ref, (A0, A1, A2) = self.affine
            s = point["speed"] / U_ref
            A = A0 + s * A1 + (s * s) * A2
            U, mach = self.flow(point["speed"], point["omega"], point["inflow"])
            basis = self.shapes if self.route == "modal" else np.eye(self.size)
            n = basis.shape[1]
            comp = np.zeros(self.z.size, bool)
            struct = self.fixed
        else:
            ops, structural, basis, struct, U, mach, comp = self._direct(point)
            n = structural[0].shape[0]
            if self._blocks is None:
                self._blocks = _block_gram(ops)
            A = state_matrix(ops, *structural) if self._blocks else ops.state_matrix(*structural)
        if not np.all(np.isfinite(A)):
            raise NumericalError("aeroelastic state matrix contains NaN or inf")
        return AeroelasticSystem(A, n, self.route, struct, basis, mach, U, comp)
