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

import math
from dataclasses import replace

import numpy as np
import scipy.linalg as sla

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


# Relative tolerance (of a block's largest entry) below which one U-linear
# block of the strip shares counts as a constant multiple of another.
PROPORTIONAL_RTOL = 1e-13


def _proportional_source(T, i, kept, rtol):
    """``(j, ratio)`` if block ``i`` of the shares ``T[strip, block, N, N]``
    is ``ratio`` times the kept block ``j`` at every strip (least-squares
    ratio, residual at most ``rtol`` of block ``i``'s largest entry), else None."""
    b = T[:, i]
    scale = np.abs(b).max()
    for j in kept:
        a = T[:, j]
        aa = float(np.vdot(a, a))
        if aa == 0.0:
            continue
        ratio = float(np.vdot(a, b)) / aa
        if np.abs(b - ratio * a).max() <= rtol * scale:
            return j, ratio
    return None


def _rectangles(cells):
    """``cells`` ``[(block row, block column)]`` as rectangles ``(rows, cols,
    members)``: all of them as one if they fill a contiguous grid row by row
    (the order of ``pieces["blocks"]``), else one per cell."""
    rows = sorted({r for r, _ in cells})
    cols = sorted({c for _, c in cells})
    if cells == [(r, c) for r in rows for c in cols] and rows == list(range(rows[0], rows[-1] + 1)) \
            and cols == list(range(cols[0], cols[-1] + 1)):
        return [(range(rows[0], rows[-1] + 1), range(cols[0], cols[-1] + 1), list(range(len(cells))))]
    return [(range(r, r + 1), range(c, c + 1), [n]) for n, (r, c) in enumerate(cells)]


def _distinct_shares(pieces, N):
    """The strip pieces of :meth:`AeroelasticModel._strip_polynomials` with
    only the distinct U-linear blocks in ``T1`` (the per-point GEMM ``U @ T1``
    and its memory traffic are the largest part of a sweep point's sums).

    Why blocks repeat: Jones's two-term Wagner approximation gives the two lag
    fields the same source (the downwash: ``S1``'s blocks of both fields are
    equal), loads on the structure in the ratio ``A2 b2 : A1 b1`` (``G``'s
    column blocks, 0.335 / 0.165) and decay rates ``b2 : b1`` (``Lam``'s
    diagonal blocks, 0.3 / 0.0455); and where the v0 and phi trial functions
    are the same (a blade of one basis) even blocks of different operators are
    the same outer product at every strip, times constant coefficients.
    Every block is tested (:func:`_proportional_source`, tolerance
    :data:`PROPORTIONAL_RTOL`), so a case without this structure keeps all
    its blocks.

    In the result ``T1``'s columns are runs, ``pieces["blocks"]`` one
    ``(operator, row, col, h, w)`` per run: the run is the row-major ``h x w``
    part of the operator at ``row, col`` (an operator's kept blocks that fill
    a grid form one run, so a full operator is one contiguous add), and
    ``pieces["copies"]`` the proportional blocks, ``(operator, row, col, h, w,
    run, sub_row, sub_col, ratio)``: ``ratio`` times the run's ``h x w`` part
    at ``sub_row, sub_col``."""
    T1, blocks = pieces["T1"], pieces["blocks"]
    P = T1.shape[0]
    T = T1.reshape(P, len(blocks), N, N)
    kept, source = [], {}
    for i in range(len(blocks)):
        found = _proportional_source(T, i, kept, PROPORTIONAL_RTOL)
        if found is None:
            kept.append(i)
        else:
            source[i] = found
    runs, columns, twins, where = [], [], [], {}     # where: kept block -> (run, sub_row, sub_col)
    names = list(dict.fromkeys(name for name, _, _ in blocks))
    for name in names:
        own = [i for i in kept if blocks[i][0] == name]
        if not own:
            continue
        cells = [(blocks[i][1] // N, blocks[i][2] // N) for i in own]
        for rows, cols, members in _rectangles(cells):
            grid = np.empty((P, len(rows), N, len(cols), N))
            start = sum(c.shape[1] for c in columns)
            twin = start + np.arange(grid[0].size).reshape(grid.shape[1:])
            for m in members:
                r, c = cells[m]
                grid[:, r - rows.start, :, c - cols.start, :] = T[:, own[m]]
                if _symmetric(T[:, own[m]], PROPORTIONAL_RTOL):
                    cell = twin[r - rows.start, :, c - cols.start, :]
                    cell[np.tril_indices(N, -1)] = cell.T[np.tril_indices(N, -1)]
                where[own[m]] = (len(runs), (r - rows.start) * N, (c - cols.start) * N)
            runs.append((name, rows.start * N, cols.start * N, len(rows) * N, len(cols) * N))
            columns.append(grid.reshape(P, -1))
            twins.append(twin.ravel())
    copies = []
    for i, (j, ratio) in source.items():
        name, row, col = blocks[i]
        run, sub_row, sub_col = where[j]
        copies.append((name, row, col, N, N, run, sub_row, sub_col, ratio))
    T1, gather = _distinct_columns(np.concatenate(columns, axis=1), np.concatenate(twins))
    return dict(pieces, T1=T1, gather=gather, blocks=runs, copies=_merged_copies(copies, runs))


def _symmetric(block, rtol):
    """Whether the shares ``block[strip, N, N]`` are symmetric at every strip
    to ``rtol`` of their largest entry (the products of a trial function
    and itself with a scalar coefficient: ``Ca``'s and ``Lam``'s diagonal
    blocks, ``S1``'s, ``G``'s from the phi field)."""
    return bool(np.abs(block - block.transpose(0, 2, 1)).max() <= rtol * np.abs(block).max())


def _distinct_columns(runs, twin):
    """The columns of ``runs`` that are not another's twin (a symmetric
    block's lower triangle, the same as its upper one), contiguous, and the
    gather ``linear = (U @ T1)[:, gather]`` that restores all the runs'
    columns (None: no twins)."""
    own = twin == np.arange(twin.size)
    if own.all():
        return np.ascontiguousarray(runs), None
    compact = np.cumsum(own) - 1
    return np.ascontiguousarray(runs[:, own]), compact[twin]


def _merged_copies(copies, runs):
    """The copies of :func:`_distinct_shares` with those of one operator that
    take one whole run at one ratio (to round-off: within
    :data:`PROPORTIONAL_RTOL` of each other) in the run's arrangement merged
    into one (``G``'s second column of blocks from its first: one add)."""
    merged, done = [], set()
    for n, (name, row, col, h, w, run, sub_row, sub_col, ratio) in enumerate(copies):
        if n in done:
            continue
        _, _, _, rh, rw = runs[run]
        group = [m for m, c in enumerate(copies) if c[0] == name and c[5] == run and m not in done
                 and abs(c[8] - ratio) <= PROPORTIONAL_RTOL * abs(ratio)
                 and (c[1] - row, c[2] - col) == (c[6] - sub_row, c[7] - sub_col)]
        cells = {(copies[m][6], copies[m][7]) for m in group}
        whole = {(a, b) for a in range(0, rh, h) for b in range(0, rw, w)}
        if (sub_row, sub_col) == (0, 0) and cells == whole and len(group) > 1:
            done.update(group)
            merged.append((name, row, col, rh, rw, run, 0, 0, ratio))
        else:
            done.add(n)
            merged.append(copies[n])
    return merged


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
        # the flat strip layout, the lag Gram matrix and its inverse, the sums' buffer
        self._dK = self._slices = self._standard = self._adds = None
        self._E = self._gram_inv = self._flat = None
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
        ``w r^2``), the U-linear pieces each strip's share of the U^1 part."""
        aero = self.case.aero
        P = self.z.size
        r = self.case.operating.hub_radius + self.z
        cl = self._wagner_lift_slopes()
        from twbgen_generated import aero_wagner
        # the coefficients at U = 1, once for the three sums (the weights
        # enter only the sums)
        c = aero_wagner.coefficients_at_points(self.w, aero.density, self.b_q, np.ones(P), self.a_q, cl,
                                               math.sin(self.sweep), math.cos(self.sweep))
        part0, part2 = self._wagner_parts(powers=(0, 2), cl=cl, coefficients=c)
        (part2r,) = self._wagner_parts(weights=self.w * r * r, powers=(2,), cl=cl, coefficients=c)

        def flat(ops):
            return np.concatenate([getattr(ops, k).ravel() for k in self._OPERATORS])
        B3 = np.stack([self.B_aero[0, :2], self.B_aero[1, :2], self.B_aero[1, :2]])
        shapes = [getattr(part0, k).shape for k in self._OPERATORS]
        c = np.where((aero_wagner.SPEED_POWER == 1)[:, None], c, 0.0)
        used, T1 = aero_wagner.shares_by_point(c, B3, self.w, np.ones(P, bool), 0, shapes)
        T0, T2, T2r = flat(part0), flat(part2), flat(part2r)
        # Where the pieces go, so that the per-point sums are dense slices
        # (scattered column adds cost more than the products): the U^2 parts
        # operator by operator, the U-linear shares block by block (each N*N
        # run of ``used`` is one block of one operator, row-major)
        N = self.N
        starts = np.cumsum([0] + [int(np.prod(sh)) for sh in shapes])
        filled = np.logical_or.reduceat((T2 != 0.0) | (T2r != 0.0), starts[:-1]).tolist()
        square = [slice(a, b) for a, b, f in zip(starts[:-1], starts[1:], filled) if f]
        firsts = used[::N * N]
        ops = np.searchsorted(starts, firsts, side="right") - 1
        rows, cols = np.divmod(firsts - starts[ops], np.array([sh[1] for sh in shapes])[ops])
        blocks = [(self._OPERATORS[k], row, col) for k, row, col in zip(ops.tolist(), rows.tolist(), cols.tolist())]
        return _distinct_shares({"shapes": shapes, "T0": T0, "T1": np.ascontiguousarray(T1), "blocks": blocks,
                "square": [(sl, T2[sl].copy(), T2r[sl].copy()) for sl in square], "template": part0}, N)

    def _strip_operators(self, pieces, omega, inflow, U):
        """Wagner operators of a rotating blade from the strip pieces."""
        flat = self._strip_sums(pieces, np.array([omega]), np.array([inflow]), np.asarray(U)[None])[0]
        values = {k: flat[a:b].reshape(shape) for k, (a, b, shape) in zip(self._OPERATORS, self._strip_slices(pieces))}
        template = pieces["template"]
        E = self._gram_E(template)
        return replace(template, E=E, compressible=np.zeros(self.z.size, bool), **values)

    def _gram_E(self, template):
        if self._E is None:
            gram = (self.B_aero[1, 0] * self.w) @ self.B_aero[1, 0].T
            self._E = aero_ops.lag_gram(gram, len(template.lag_names))
        return self._E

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
        """The strips' lift slopes at M = 0, as on every Wagner strip (3-29)."""
        zeros = np.zeros(self.z.size)
        return lift_slope_mod.strip_lift_slopes(self.case.aero.lift_slope, zeros, zeros.astype(bool),
                                                self.aspect_ratio, self.sweep)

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
        if any(np.any(ops.Ma) or np.any(ops.S2) for ops in parts[1:]):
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
        lhs = np.zeros((size, size))
        lhs[:n, :n] = eye
        lhs[n:2 * n, n:2 * n] = Ms + PT @ parts[0].Ma @ P
        lhs[2 * n:, n:2 * n] = -(parts[0].S2 @ P)
        lhs[2 * n:, 2 * n:] = parts[0].E
        sides = np.zeros((size, len(parts) * size))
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
        pieces = np.linalg.solve(lhs, sides)
        return U_ref, [np.ascontiguousarray(pieces[:, d * size:(d + 1) * size]) for d in range(len(parts))]

    # -- systems ------------------------------------------------------------------
    def state_matrices(self, values):
        """The state matrices ``A[point]`` at ``vary = values`` (the same
        matrices as :meth:`system`; with the speed-affine split all of them at
        once)."""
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
            return A
        points = [self.point(v) for v in values]
        if self.strips is not None and self.route == "modal" and points:
            return self._rotating_states(points)[0]
        return np.stack([self.system_at(**p).A for p in points])

    def _rotating_modes(self, omegas, with_values=False):
        """The first ``modes`` mass-normalised modes of the blade at each rotor
        speed, ``shapes[point, :, mode]``.  ``M`` does not depend on Omega and
        ``K = K0 + Omega^2 dK`` (:meth:`StructuralModel.at_omega`), so the
        generalized problem is reduced to standard form once, ``C(Omega) =
        L^-1 K L^-T`` with ``M = L L^T``, and all rotor speeds are solved by
        one stacked symmetric eigen-solve, ``Phi = L^-T Y``.  An eigenvector's
        sign is arbitrary; each mode's is set against the modes at rest (its
        largest component in them positive), so that the modal coordinates of
        neighbouring rotor speeds correlate (the tracking compares them).
        ``with_values``: ``(omega^2[point, mode], shapes)``."""
        if self._standard is None:
            M, K0 = self.at_rest.M, self.at_rest.K
            try:
                L = np.linalg.cholesky(M)
            except np.linalg.LinAlgError as exc:
                raise NumericalError(f"structural eigen-solver failed: the mass matrix is not positive definite"
                                     f"{conditioning_hint(self.at_rest.basis, self.at_rest.trial_functions)}") from exc
            Linv = sla.solve_triangular(L, np.eye(M.shape[0]), lower=True)
            self._dK = self.spun.K - K0
            C0, D = (Linv @ X @ Linv.T for X in (K0, self._dK))
            m = min(self.modes, M.shape[0])
            reference = np.linalg.eigh(C0)[1][:, :m]
            reference *= np.where(reference[np.abs(reference).argmax(axis=0), np.arange(m)] < 0.0, -1.0, 1.0)
            self._standard = (Linv.T, 0.5 * (C0 + C0.T), 0.5 * (D + D.T), reference, m)
        LinvT, C0, D, reference, m = self._standard
        om2 = np.asarray(omegas, dtype=float) ** 2
        C = C0 + om2[:, None, None] * D
        if not np.all(np.isfinite(C)):
            raise NumericalError(f"structural stiffness contains NaN or inf at omega = {omegas}")
        try:
            w2, Y = np.linalg.eigh(C)
        except np.linalg.LinAlgError as exc:
            raise NumericalError(f"structural eigen-solver failed: {exc}") from exc
        Y = Y[:, :, :m]
        overlap = np.matmul(reference.T, Y)                  # [point, reference mode, mode]
        pick = overlap[np.arange(len(om2))[:, None], np.abs(overlap).argmax(axis=1), np.arange(m)]
        Y = Y * np.where(pick < 0.0, -1.0, 1.0)[:, None, :]
        if with_values:
            return w2[:, :m], np.matmul(LinvT, Y)
        return np.matmul(LinvT, Y)

    def _rotating_states(self, points):
        """``(A[point], shapes[point])``: state matrices and modal bases along
        a rotor-speed or inflow sweep on the modal route with the Wagner strip
        pieces (whose lag mass is block diagonal by construction): the
        operations of :meth:`_strip_operators`, :meth:`_reduce` and
        :func:`state_matrix` on the modes of :meth:`_rotating_modes`, all
        points at once (stacked ``eigh``, ``matmul`` and ``solve``, the same
        per-point LAPACK/BLAS calls as for one point; the strip speeds of
        all points in one matrix product, whose rows may differ from a
        single point's by round-off: BLAS forwards a one-row product to its
        matrix-vector kernel).  The operators that are adjacent in the flat
        pieces (``Ma, Ca, Ka``; ``S2, S1, S0``) are projected as one stack
        each: the same products, matrix by matrix, as one call each.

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
            Ms, Gs, Ks = (np.broadcast_to(X, (k,) + X.shape) for X in self.projected)
        else:
            w2, shapes = self._rotating_modes(omegas, with_values=True)
            om = om_[:, :, None]
            m = shapes.shape[2]
            Gs = om * np.matmul(np.matmul(shapes.transpose(0, 2, 1), self.spun.G), shapes)
            Ms = np.broadcast_to(np.eye(m), (k, m, m))
            Ks = np.zeros((k, m, m))
            Ks[:, np.arange(m), np.arange(m)] = w2
        # the strip speeds of every point, and the operators' sums into a
        # buffer kept between calls
        U = aero_ops.relative_speed(self.z[None, :], inflow=in_, omega=om_, hub_radius=self.case.operating.hub_radius)
        flat = self._strip_sums(pieces, om_[:, 0], in_[:, 0], U, self._sums_workspace(pieces, k))
        P = shapes if self._all_rows_aero else shapes[:, self._aero_rows]
        A = self._stacked_state_matrices(Ms, Gs, Ks, *self._modal_strip_operators(pieces, flat, P))
        if not np.all(np.isfinite(A)):
            raise NumericalError("aeroelastic state matrix contains NaN or inf")
        return A, shapes

    def _modal_strip_operators(self, pieces, flat, P):
        """The flat strip operators on the modes ``P[point, v0/phi row, mode]``
        (:meth:`_reduce`), arranged as :meth:`_stacked_state_matrices` uses
        them: ``Ma = P^T Ma P``; ``forces = [-P^T Ka P, -P^T Ca P, P^T G]``
        (the aerodynamic part of the right-hand side ``[-Kt, -Ct, G]``);
        ``S210[point, 3]`` = ``X P`` for ``X = S2, S1, S0``; and ``Lam``.
        Few, larger products (a stacked ``matmul`` is one BLAS call per
        matrix): the right projections of the operators that are adjacent in
        the flat pieces (``Ma, Ca, Ka``; ``S2, S1, S0``) one product each,
        then ``P^T`` times ``[-Ka P, -Ca P, G, Ma P]`` side by side (the signs
        flipped in that copy: exact)."""
        (a0, _, _), _, _, (g0, g1, _), (s0, _, _), _, (_, s1, _), (l0, l1, lam_shape) = self._strip_slices(pieces)
        k, rows, m = P.shape
        n_lag = pieces["shapes"][3][1]
        right = np.matmul(flat[:, a0:g0].reshape(k, 3 * rows, rows), P).reshape(k, 3, rows, m)   # [Ma; Ca; Ka] P
        S210 = np.matmul(flat[:, s0:s1].reshape(k, -1, rows), P).reshape(k, 3, -1, m)
        sides = np.empty((k, rows, 3 * m + n_lag))
        np.negative(right[:, 2], out=sides[:, :, :m])
        np.negative(right[:, 1], out=sides[:, :, m:2 * m])
        sides[:, :, 2 * m:2 * m + n_lag] = flat[:, g0:g1].reshape(k, rows, n_lag)
        sides[:, :, 2 * m + n_lag:] = right[:, 0]
        left = np.matmul(P.transpose(0, 2, 1), sides)
        Lam = flat[:, l0:l1].reshape((k,) + lam_shape)
        return left[:, :, 2 * m + n_lag:], left[:, :, :2 * m + n_lag], S210, Lam

    def _stacked_state_matrices(self, Ms, Gs, Ks, Ma, forces, S210, Lam):
        """:func:`state_matrix` at every point at once from the modal
        structure and strip operators (:meth:`_modal_strip_operators`;
        ``forces`` is overwritten): one stacked inverse of ``Mt = Ms + Ma``,
        and the lag rows with the block diagonal ``I (x) Gram^-1`` as one
        product per point."""
        k, n = Ms.shape[0], Ms.shape[1]
        nl = Lam.shape[1]
        A = np.zeros((k, 2 * n + nl, 2 * n + nl))
        A[:, :n, n:2 * n] = np.eye(n)
        forces[:, :, :n] -= Ks                  # [-Kt, -Ct, G]
        forces[:, :, n:2 * n] -= Gs
        # Mt = I + Ma on M-orthonormal modes: well conditioned (the air's
        # apparent mass is small beside the structure's), so its inverse times
        # the right-hand side is the solve to round-off, at half the cost of
        # the stacked LAPACK solve with 2n + nl right-hand sides
        np.matmul(np.linalg.inv(Ms + Ma), forces, out=A[:, n:2 * n])
        if nl:
            # [S0, S1, -Lam] + S2 A_q', added into the product (the same sums)
            rest = np.matmul(S210[:, 0], A[:, n:2 * n])
            rest[:, :, :n] += S210[:, 2]
            rest[:, :, n:2 * n] += S210[:, 1]
            rest[:, :, 2 * n:] -= Lam
            np.matmul(self._lag_gram_inverse(nl), rest, out=A[:, 2 * n:])
        return A

    def _sums_workspace(self, pieces, k):
        """:meth:`_new_workspace` for :meth:`_strip_sums` at ``k`` points,
        reused between calls of :meth:`_rotating_states` (nothing they hold
        outlives a call; they are overwritten): the flat sums, the U-linear
        product ``U @ T1`` and the adds of :meth:`_linear_adds` bound to them
        as views (a single point's sums are a few small adds: binding their
        views once saves more than the adds cost).  Per model, for the last
        few numbers of points (a sweep's grid and its refinement's single
        points); a model is not for concurrent use by several threads (each
        sweep, and each point of ``twbgen sweep``, builds its own)."""
        spaces = self._flat = {} if self._flat is None else self._flat
        space = spaces.pop(k, None)
        if space is None:
            space = self._new_workspace(pieces, k)
            while len(spaces) >= 4:
                spaces.pop(next(iter(spaces)))
        spaces[k] = space           # the most recently used last
        return space

    def _new_workspace(self, pieces, k):
        """``(flat, distinct, linear, adds)`` at ``k`` points: the flat sums,
        ``U @ T1`` (None without twin columns, :func:`_distinct_columns`),
        all the runs' columns, and the adds bound to them."""
        gather = pieces["gather"]
        flat = np.empty((k, pieces["T0"].size))
        distinct = None if gather is None else np.empty((k, pieces["T1"].shape[1]))
        linear = np.empty((k, pieces["T1"].shape[1] if gather is None else gather.size))
        return flat, distinct, linear, self._bound_adds(pieces, flat, linear)

    def _bound_adds(self, pieces, flat, linear):
        """:meth:`_linear_adds` on the arrays ``flat`` and ``linear``:
        ``(target view, source view, ratio, buffer for ratio * source or None)``."""
        bound = []
        for target, source, ratio in self._linear_adds(pieces):
            part = source(linear)
            bound.append((target(flat), part, ratio, None if ratio == 1.0 else np.empty(part.shape)))
        return bound

    def _lag_gram_inverse(self, nl):
        """``I (x) Gram^-1`` of the lag fields (one Gram matrix of the trial
        functions per field, the same for all; built at first use)."""
        if self._gram_inv is None:
            E = self._gram_E(self.strips["template"])
            gram_inv = np.linalg.inv(E[:self.N, :self.N])
            self._gram_inv = np.kron(np.eye(nl // self.N), gram_inv)
        return self._gram_inv

    def _strip_sums(self, pieces, omegas, inflows, U, workspace=None):
        """The flat operators ``[point, entry]`` of :meth:`_strip_polynomials`
        at rotor speeds ``omegas``, inflows ``inflows`` and strip speeds
        ``U[point, strip]``: ``T0 + inflow^2 T2 + Omega^2 T2r + U T1``, the
        U-linear part from the distinct blocks (:func:`_distinct_shares`);
        in new arrays, or in ``workspace`` (:meth:`_sums_workspace`)."""
        k = len(omegas)
        flat, distinct, linear, adds = self._new_workspace(pieces, k) if workspace is None else workspace
        flat[:] = pieces["T0"]
        in2, om2 = (np.asarray(inflows, dtype=float) ** 2)[:, None], (np.asarray(omegas, dtype=float) ** 2)[:, None]
        for sl, T2, T2r in pieces["square"]:
            flat[:, sl] += in2 * T2 + om2 * T2r
        if distinct is None:
            np.matmul(U, pieces["T1"], out=linear)
        else:       # the distinct columns, then their twins
            np.take(np.matmul(U, pieces["T1"], out=distinct), pieces["gather"], axis=1, out=linear)
        for target, part, ratio, scaled in adds:
            if scaled is None:
                target += part
            else:
                target += np.multiply(part, ratio, out=scaled)
        return flat

    def _linear_adds(self, pieces):
        """Where :meth:`_strip_sums` adds the U-linear runs and copies of
        :func:`_distinct_shares`: ``(target, source, ratio)``, ``target(flat)``
        the operator's part as a ``[point, h, w]`` view of the flat sums,
        ``source(linear)`` the run's part as a view of ``U @ T1``; built at
        first use."""
        if self._adds is None:
            spans = {name: span for name, span in zip(self._OPERATORS, self._strip_slices(pieces))}
            starts = np.cumsum([0] + [h * w for _, _, _, h, w in pieces["blocks"]]).tolist()

            def view(a, b, shape, row, col, h, w):
                return lambda x: x[:, a:b].reshape((x.shape[0],) + tuple(shape))[:, row:row + h, col:col + w]

            def target(name, row, col, h, w):
                a, b, shape = spans[name]
                return view(a, b, shape, row, col, h, w)

            def run_part(run, sub_row, sub_col, h, w):
                _, _, _, rh, rw = pieces["blocks"][run]
                return view(starts[run], starts[run + 1], (rh, rw), sub_row, sub_col, h, w)

            adds = [(target(name, row, col, h, w), run_part(n, 0, 0, h, w), 1.0)
                    for n, (name, row, col, h, w) in enumerate(pieces["blocks"])]
            adds += [(target(name, row, col, h, w), run_part(run, sub_row, sub_col, h, w), ratio)
                     for name, row, col, h, w, run, sub_row, sub_col, ratio in pieces["copies"]]
            self._adds = adds
        return self._adds

    def _strip_slices(self, pieces):
        """``(start, stop, shape)`` of each operator in the flat strip pieces."""
        if self._slices is None:
            slices, start = [], 0
            for shape in pieces["shapes"]:
                size = int(np.prod(shape))
                slices.append((start, start + size, shape))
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
