"""The linear aeroelastic system at one operating point (thesis 4.2.1,
4.4.2, 5.2.6): structural operators + strip aerodynamics + lag states, as a
first-order state matrix ``x' = A x``.

Two routes:

* ``"galerkin"``: the full extended-Galerkin system, structural unknowns and
  lag fields discretized by the same trial functions (5-57..5-74);
* ``"modal"`` (default for sweeps): the structure reduced to its first ``m``
  modes at the operating rotor speed (4-59..4-63, 4-106..4-147).  The modes
  are the real undamped modes of ``(K, M)``; the Coriolis matrix is projected
  onto them.  For the conservative gyroscopic structure the left eigenvectors
  are the conjugate right ones, so the same vectors serve as trial and test
  functions.  The lag fields keep their N-term Galerkin expansion, which is
  exact for a semi-chord and speed varying along the span (no mean
  semi-chord needed).

The two routes agree as ``m`` grows (tested); ``twbgen flutter`` uses the
modal route unless ``--route galerkin`` is given.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack as sla_lapack

from twbgen.aero import lift_slope as lift_slope_mod
from twbgen.aero import operators as aero_ops
from twbgen.errors import CaseError, NumericalError
from twbgen.structure import structural_model

ROUTES = ("modal", "galerkin")


def is_rotating(case, vary=None):
    return vary in ("omega", "inflow") or case.operating.omega > 0.0


def flow_at(case, z, rotating, point=None):
    """Relative speed and Mach number at spanwise points ``z``, at the case's
    operating point or at ``point`` (anything with ``speed``, ``omega`` and
    ``inflow``, e.g. :class:`twbgen.analyses.base.OperatingPoint`)."""
    op = case.operating if point is None else point
    if rotating:
        U = aero_ops.relative_speed(z, inflow=op.inflow, omega=op.omega, hub_radius=case.operating.hub_radius)
    else:
        U = np.full(z.shape, op.speed)
    return U, U / case.aero.speed_of_sound


def offsets_at(case, eta):
    s = case.structure.sections
    if s is not None and s.a is not None:
        return np.interp(eta, s.stations, s.a)
    return np.full(eta.shape, case.aero.a)


def _check_mach(case, mach, compressible, point=None):
    """The local Mach numbers of the indicial strips lie where the chosen
    indicial functions are defined (:mod:`twbgen.aero.validity`: 0..0.85 for
    the fit to exact theory, 0.3..0.85 for the thesis's procedure)."""
    from twbgen.aero import validity
    model = case.aero.model
    if model in ("indicial", "mixed") and np.any(compressible):
        bad = mach[compressible]
        lo = validity.THESIS_MACH_MIN if case.aero.indicial_functions == "thesis" else 0.0
        hi = validity.MACH_LIMIT
        if bad.min() < lo - 1e-12 or bad.max() > hi + 1e-12:
            op = case.operating if point is None else point
            raise CaseError(f"aero.model = {model!r}: local Mach number {bad.min():.3f}..{bad.max():.3f} "
                            f"is outside the indicial model's validity {lo:g}..{hi:g} (operating point "
                            f"speed {op.speed:g} m/s, omega {op.omega:g} rad/s; "
                            f"aero.indicial_functions = {case.aero.indicial_functions!r})")


def check_flow(case, rotating):
    """The aerodynamic model's validity at the case's operating point, on
    the structural quadrature points, without assembling anything (the same
    test :func:`aero_operators` makes): lets an analysis refuse a range
    before computing instead of failing mid-sweep."""
    from twbgen.aero import validity
    from twbgen.structure import quadrature
    if case.aero.model not in ("indicial", "mixed"):
        return
    z, _ = quadrature(case, case.solver.trial_functions)
    _, mach = flow_at(case, z, rotating)
    compressible = validity.compressible_mask(case, z, mach)
    if case.aero.switch_radius > 0.0:
        mach = validity.coefficient_mach(case, mach, compressible)
    _check_mach(case, mach, compressible)


def indicial_strips(case, z, mach, compressible=None, point=None):
    """``(mach, compressible)`` of the strips at ``z``: which use the indicial
    model (``compressible`` given: the mixed model's fixed region; else
    :func:`twbgen.aero.validity.compressible_mask`) and the Mach numbers their
    coefficients are evaluated at (a fixed region holds the thesis's
    procedure at its M = 0.3 floor), checked against the model's validity."""
    from twbgen.aero import validity
    model = case.aero.model
    fixed_regions = (model == "mixed" and compressible is not None) or case.aero.switch_radius > 0.0
    if model == "mixed" and compressible is not None:
        compressible = np.asarray(compressible, bool)
    else:
        compressible = validity.compressible_mask(case, z, mach)
    if fixed_regions:
        mach = validity.coefficient_mach(case, mach, compressible)
    _check_mach(case, mach, compressible, point)
    return mach, compressible


def aero_operators(case, struct, rotating, compressible=None, point=None):
    """Aerodynamic operators on the structural quadrature, embedded in the
    structural vector of ``struct``.  ``compressible`` (mixed model) fixes which
    quadrature points use the indicial model; points held compressible below
    Mach 0.3 use the M = 0.3 indicial coefficients and lift slope (the
    procedure's validity limit).  ``point``: the operating point (default the
    case's; see :func:`flow_at`)."""
    model = case.aero.model
    z, w = struct.z, struct.w
    eta = z / struct.length
    U, mach = flow_at(case, z, rotating, point)
    mach, compressible = indicial_strips(case, z, mach, compressible, point)
    sweep = math.radians(case.aero.sweep_deg)
    if model == "none":
        # no air: a `sections` case need not give a chord
        cl, b = np.zeros_like(z), np.ones_like(z)
    else:
        cl = lift_slope_mod.strip_lift_slopes(case.aero.lift_slope, mach, compressible, case.aspect_ratio(),
                                              sweep)
        b = np.asarray(case.semi_chord_at(eta), dtype=float) * np.ones_like(z)
    a = offsets_at(case, eta)
    iv, ip = struct.fields.index("v0"), struct.fields.index("phi")
    B = np.stack([struct.B[iv, :2], struct.B[ip, :2]])   # lag fields take phi's functions
    ops = aero_ops.assemble(model, struct.basis, struct.trial_functions, struct.length, z, w, b, U, mach,
                            a, cl, sweep=sweep, density=case.aero.density, mach_switch=case.aero.mach_switch,
                            B=B, compressible=compressible if model == "mixed" else None,
                            indicial_functions=case.aero.indicial_functions)
    N = struct.trial_functions
    return ops.embed(struct.M.shape[0], iv * N, ip * N), U, mach, compressible


@dataclass
class AeroelasticSystem:
    A: np.ndarray            # state matrix
    n_struct: int            # structural coordinates (q); state = [q, q', lags]
    route: str
    struct: object           # StructuralModel
    basis: np.ndarray        # structural vector = basis @ q (identity for galerkin)
    mach: np.ndarray
    speed: np.ndarray
    compressible: np.ndarray

    def structural_part(self, vec):
        """Structural displacement vector (Galerkin coefficients) of a state vector."""
        return self.basis @ vec[: self.n_struct]


def structural_modes(struct, m):
    """Real undamped modes of (K, M), mass normalised: (omega^2, Phi), the
    first ``m``.  LAPACK's ``dsygvx`` for the lowest ``m`` (what
    ``scipy.linalg.eigh(K, M, subset_by_index=...)`` calls, bit for bit),
    called directly: its wrapper's checks cost more than the solve of a
    small problem."""
    K, M = struct.K, struct.M
    n = M.shape[0]
    from twbgen.structure import conditioning_hint
    hint = conditioning_hint(struct.basis, struct.trial_functions)
    if not (np.isfinite(K).all() and np.isfinite(M).all()):
        raise NumericalError(f"structural eigen-solver failed: the structural matrices contain NaN or inf{hint}")
    count = min(m, n)
    if count < 1:
        raise NumericalError(f"structural eigen-solver failed: {m} modes requested of {n} unknowns")
    work, info = sla_lapack.dsygvx_lwork(n, uplo="L")
    w2, phi, found, _, info = sla_lapack.dsygvx(K, M, itype=1, jobz="V", range="I", uplo="L", il=1, iu=count,
                                                lwork=int(work.real) if info == 0 else max(1, 8 * n))
    if info > n:
        raise NumericalError(f"structural eigen-solver failed: the leading minor of order {info - n} of the mass "
                             f"matrix is not positive definite{hint}")
    if info != 0:
        raise NumericalError(f"structural eigen-solver failed: LAPACK dsygvx info = {info}{hint}")
    return w2[:found], phi[:, :found]


def build_system(case, route="modal", modes=None, rotating=None, struct=None, shapes=None,
                 compressible=None):
    """The state matrix at the case's operating point.  ``struct`` and the
    modal ``shapes`` may be passed in when they do not change along a sweep."""
    if route not in ROUTES:
        raise CaseError(f"--route: expected one of {ROUTES}, got {route!r}")
    rotating = is_rotating(case) if rotating is None else rotating
    struct = struct or structural_model(case)
    ops, U, mach, comp = aero_operators(case, struct, rotating, compressible)
    if route == "modal":
        m = int(modes or case.solver.modes)
        phi = shapes if shapes is not None else structural_modes(struct, m)[1]
        Ms, Gs, Ks = (phi.T @ X @ phi for X in (struct.M, struct.G, struct.K))
        ops = ops.project(phi)
        basis = phi
    else:
        Ms, Gs, Ks = struct.M, struct.G, struct.K
        basis = np.eye(struct.M.shape[0])
    A = ops.state_matrix(Ms, Gs, Ks)
    if not np.all(np.isfinite(A)):
        raise NumericalError("aeroelastic state matrix contains NaN or inf")
    return AeroelasticSystem(A, Ms.shape[0], route, struct, basis, mach, U, comp)
