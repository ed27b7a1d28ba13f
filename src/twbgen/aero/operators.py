"""Aerodynamic operators of the Galerkin system (the Python entry point).

:func:`assemble` evaluates the generated kernels (``twbgen_generated.aero_wagner``,
``twbgen_generated.aero_indicial``, derived in ``derive/aero.py``) by spanwise
quadrature and returns an :class:`AeroOperators`.

State layout
------------
Structural unknowns of the aerodynamic operators: the Galerkin coefficients of
``v0`` then ``phi``, ``q = [c_v0(1..N), c_phi(1..N)]`` (size ``2N``).
Lag states: each lag *field* ``B_j(z, t)`` (one per strip lag function) is
expanded in the same N trial functions, ``B_j = sum_k psi_k(z) beta_jk(t)``
(thesis 5-57..5-60); ``b = [beta_1(1..N), beta_2(1..N), ...]`` in the order of
:attr:`AeroOperators.lag_names`:

* ``"wagner"``: ``wagner.B1, wagner.B2`` (2N lag unknowns);
* ``"indicial"``: ``indicial.B{i}_{f}`` for f = c, cM, cq, cMq, i = 1..3 (12N)
  with ``indicial_functions = "thesis"``; with ``"exact"`` i = 1..7 for
  f = c, cq only (the cM, cMq twins merged: 14N);
* ``"mixed"``: the two Wagner fields then the twelve indicial fields (14N).
  Each field spans the whole blade but is forced, and loads the structure,
  only where its model acts (Wagner where the local Mach number is at most
  ``mach_switch``, indicial beyond); elsewhere it obeys ``B_t + lambda B = 0``
  from rest and stays zero.  This is the unpadded equivalent of 5-68..5-74:
  with every strip in one regime the other model's fields decouple and only
  add their decay eigenvalues (checked by the tests).

Equations (first order in the lag states; ``'`` = d/dt)::

    (Ms + Ma) q'' + (Cs + Ca) q' + (Ks + Ka) q - G b = 0
    E b' + Lam b = S2 q'' + S1 q' + S0 q

``Ma, Ca, Ka`` are minus the derivatives of the generalized aerodynamic forces
``int (L psi_k^v + M psi_k^phi) dz`` (4-15) with respect to ``q'', q', q``;
``E = diag(int psi psi^T dz)`` per field; ``Lam = diag(int lambda_j psi psi^T dz)``
with ``lambda_j = beta_j U cos(L) / b(z)`` (no mean semi-chord needed).

Modal route (the flutter issue): :meth:`AeroOperators.embed` places the
operators in a larger structural vector; :meth:`AeroOperators.project` takes
right/left modal matrices ``R, Lm`` of that vector and returns
``Lm^T Ma R``, ``Lm^T Ca R``, ``Lm^T Ka R``, ``Lm^T G``, ``S R`` (the lag
states keep their N-term Galerkin expansion, exact for varying ``U/b``).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from twbgen.aero import indicial
from twbgen.basis import basis_values
from twbgen.errors import CaseError

MODELS = ("none", "wagner", "indicial", "mixed")


def _kernels():
    from twbgen_generated import aero_indicial, aero_wagner
    return {"wagner": (aero_wagner.wagner_assemble, aero_wagner.LAGS),
            "indicial": (aero_indicial.indicial_assemble, aero_indicial.LAGS)}


def relative_speed(z, inflow=0.0, omega=0.0, hub_radius=0.0, speed=None):
    """Local relative speed: ``speed`` for a fixed wing, otherwise
    ``U_r = sqrt(inflow^2 + (omega (hub_radius + z))^2)`` (4-80, 5-35)."""
    z = np.asarray(z, dtype=float)
    if speed is not None:
        return np.full(z.shape, float(speed))
    return np.sqrt(inflow ** 2 + (omega * (hub_radius + z)) ** 2)


@dataclass
class AeroOperators:
    """Aerodynamic operators; see the module docstring for the layout."""
    N: int
    lag_names: tuple
    Ma: np.ndarray
    Ca: np.ndarray
    Ka: np.ndarray
    G: np.ndarray
    E: np.ndarray
    Lam: np.ndarray
    S2: np.ndarray
    S1: np.ndarray
    S0: np.ndarray
    compressible: np.ndarray      # per quadrature point: indicial model acts
    fields: tuple = ("v0", "phi")

    @property
    def n_struct(self):
        return self.Ma.shape[0]

    @property
    def n_lag(self):
        return self.E.shape[0]

    def embed(self, size, v0_offset, phi_offset):
        """Operators for a structural vector of ``size`` unknowns in which the
        ``v0`` block starts at ``v0_offset`` and the ``phi`` block at
        ``phi_offset`` (each N long)."""
        N = self.N
        idx = np.concatenate([v0_offset + np.arange(N), phi_offset + np.arange(N)])
        sq = {}
        for name in ("Ma", "Ca", "Ka"):
            big = np.zeros((size, size))
            big[np.ix_(idx, idx)] = getattr(self, name)
            sq[name] = big
        G = np.zeros((size, self.n_lag))
        G[idx, :] = self.G
        S = {}
        for name in ("S2", "S1", "S0"):
            big = np.zeros((self.n_lag, size))
            big[:, idx] = getattr(self, name)
            S[name] = big
        return replace(self, G=G, **sq, **S)

    def project(self, R, Lm=None):
        """Modal reduction ``q = R eta`` tested with ``Lm`` (default ``R``);
        ``R, Lm``: (n_struct x m), from :meth:`embed`-compatible vectors."""
        Lm = R if Lm is None else Lm
        LT = np.conj(Lm).T
        return replace(self, Ma=LT @ self.Ma @ R, Ca=LT @ self.Ca @ R, Ka=LT @ self.Ka @ R,
                       G=LT @ self.G, S2=self.S2 @ R, S1=self.S1 @ R, S0=self.S0 @ R)

    def merged(self):
        """Drop the redundant compressible lag fields: ``B_icM`` obeys the
        same equation as ``B_ic`` and ``B_icMq`` the same as ``B_icq``
        (3-89), so their load columns are added to the kept field and the
        field removed (6 instead of 12 per strip; the removed ones only carried
        the uncoupled eigenvalues ``-beta_i Un/b``).  Kept names lose the
        ``_cM`` / ``_cMq`` entries."""
        N = self.N
        names = list(self.lag_names)
        keep, G = [], self.G.copy()
        for j, name in enumerate(names):
            model, _, lag = name.partition(".")
            base, _, f = lag.partition("_")
            twin = {"cM": "c", "cMq": "cq"}.get(f)
            if model == "indicial" and twin is not None:
                k = names.index(f"indicial.{base}_{twin}")
                G[:, k * N:(k + 1) * N] += self.G[:, j * N:(j + 1) * N]
            else:
                keep.append(j)
        idx = np.concatenate([np.arange(j * N, (j + 1) * N) for j in keep]) if keep else np.zeros(0, int)
        return replace(self, lag_names=tuple(names[j] for j in keep), G=G[:, idx],
                       E=self.E[np.ix_(idx, idx)], Lam=self.Lam[np.ix_(idx, idx)],
                       S2=self.S2[idx], S1=self.S1[idx], S0=self.S0[idx])

    def state_matrix(self, Ms, Cs, Ks):
        """``A`` of ``x' = A x`` with ``x = [q, q', b]`` for structural
        ``Ms, Cs, Ks`` of the same size as :attr:`Ma` (after :meth:`embed`
        or :meth:`project`)."""
        lhs, rhs = self.pencil(Ms, Cs, Ks)
        return np.linalg.solve(lhs, rhs)

    def pencil(self, Ms, Cs, Ks):
        """Both sides of ``lhs x' = rhs x`` (``A = lhs^-1 rhs``)."""
        n, nl = self.n_struct, self.n_lag
        Mt, Ct, Kt = Ms + self.Ma, Cs + self.Ca, Ks + self.Ka
        lhs = np.zeros((2 * n + nl, 2 * n + nl), dtype=np.result_type(Mt, self.E))
        rhs = np.zeros_like(lhs)
        lhs[:n, :n] = np.eye(n)
        lhs[n:2 * n, n:2 * n] = Mt
        lhs[2 * n:, n:2 * n] = -self.S2
        lhs[2 * n:, 2 * n:] = self.E
        rhs[:n, n:2 * n] = np.eye(n)
        rhs[n:2 * n, :n] = -Kt
        rhs[n:2 * n, n:2 * n] = -Ct
        rhs[n:2 * n, 2 * n:] = self.G
        rhs[2 * n:, :n] = self.S0
        rhs[2 * n:, n:2 * n] = self.S1
        rhs[2 * n:, 2 * n:] = -self.Lam
        return lhs, rhs


INDICIAL_FUNCTIONS = ("exact", "thesis")


def leading_edge_coefficients(mach_q, active, functions="thesis"):
    """``(A[p, f, i], lam[p, i])`` at the active points (zeros elsewhere):
    ``A[p, f] = (A0, Ad, A1..)`` per function f = c, cM, cq, cMq, ``lam`` the
    exponents, for the kernel's ``INDICIAL_LAGS`` lag terms.

    ``functions = "thesis"``: :func:`twbgen.aero.indicial.leading_edge` (three
    lags, Mach-independent exponents, no apparent-mass term; the unused lags
    get zero coefficients).  ``"exact"``: :func:`twbgen.aero.fitted.coefficients`
    (the fit to Possio's theory), computed once per distinct Mach number.
    """
    from twbgen.aero import fitted
    from twbgen_generated import aero_indicial
    nl = len(aero_indicial.LAGS) // 4
    npts = len(mach_q)
    A = np.zeros((npts, 4, nl + 2))
    lam = np.ones((npts, nl))
    act = np.flatnonzero(active)
    if functions == "exact":
        if act.size:
            uniq, inv = np.unique(np.asarray(mach_q, dtype=float)[act], return_inverse=True)
            Au, lu = fitted.coefficients(uniq)
            A[act], lam[act] = Au[inv], lu[inv]
        return A, lam
    if functions != "thesis":
        raise CaseError(f"aero.indicial_functions = {functions!r}: expected one of {INDICIAL_FUNCTIONS}")
    cache = {}
    for p in act:
        m = float(mach_q[p])
        if m not in cache:
            le = indicial.leading_edge(m)
            cache[m] = np.array([[le.A[f][0], 0.0, *le.A[f][1:]] + [0.0] * (nl - 3)
                                 for f in indicial.FUNCTIONS])
        A[p] = cache[m]
        lam[p, :3] = indicial.BETAS
    return A, lam


def _drop_idle_lags(ops, keep_names):
    """Remove lag fields (and their rows/columns) not in ``keep_names``: the
    lag terms the thesis's procedure leaves at zero coefficient (their fields
    are forced but load nothing; dropping them only removes their uncoupled
    decay eigenvalues)."""
    N = ops.N
    keep = [j for j, n in enumerate(ops.lag_names) if n in keep_names]
    idx = np.concatenate([np.arange(j * N, (j + 1) * N) for j in keep]) if keep else np.zeros(0, int)
    return replace(ops, lag_names=tuple(ops.lag_names[j] for j in keep), G=ops.G[:, idx],
                   E=ops.E[np.ix_(idx, idx)], Lam=ops.Lam[np.ix_(idx, idx)],
                   S2=ops.S2[idx], S1=ops.S1[idx], S0=ops.S0[idx])


def _zero_operators(N, lag_fields):
    """``Ma, Ca, Ka, G, S2, S1, S0, Lam`` as zeros: 2 structural fields
    (``v0``, ``phi``) and ``lag_fields`` lag fields of ``N`` trial functions."""
    ns, nl = 2 * N, lag_fields * N
    return (np.zeros((ns, ns)), np.zeros((ns, ns)), np.zeros((ns, ns)), np.zeros((ns, nl)),
            np.zeros((nl, ns)), np.zeros((nl, ns)), np.zeros((nl, ns)), np.zeros((nl, nl)))


def operator_shapes(N, lag_fields):
    """Shapes of ``Ma, Ca, Ka, G, S2, S1, S0, Lam`` (those of :func:`_zero_operators`)."""
    ns, nl = 2 * N, lag_fields * N
    return [(ns, ns), (ns, ns), (ns, ns), (ns, nl), (nl, ns), (nl, ns), (nl, ns), (nl, nl)]


def operators_from_flat(flat, N, lag_names, E, compressible):
    """The :class:`AeroOperators` whose ``Ma, Ca, Ka, G, S2, S1, S0, Lam`` are
    ``flat`` (those flattened one after another, :func:`operator_shapes`),
    on a copy of ``flat``."""
    flat = np.array(flat, dtype=float)
    parts, start = [], 0
    for shape in operator_shapes(N, len(lag_names)):
        size = shape[0] * shape[1]
        parts.append(flat[start:start + size].reshape(shape))
        start += size
    Ma, Ca, Ka, G, S2, S1, S0, Lam = parts
    return AeroOperators(N, tuple(lag_names), Ma, Ca, Ka, G, E, Lam, S2, S1, S0, compressible)


def _per_point(x, npts):
    """``x`` as a contiguous float array of one value per point (scalars broadcast)."""
    x = np.asarray(x, dtype=float)
    if x.shape == (npts,) and x.flags.c_contiguous:
        return x
    return np.ascontiguousarray(np.broadcast_to(x, (npts,)))


def lag_gram(gram, fields):
    """``E = I (x) Gram``: the Gram matrix of the trial functions on the
    diagonal block of each of ``fields`` lag fields (``np.kron``'s values,
    without its general product)."""
    N = gram.shape[0]
    E = np.zeros((fields * N, fields * N))
    for j in range(fields):
        E[j * N:(j + 1) * N, j * N:(j + 1) * N] = gram
    return E


def _field_basis(B, basis_kind, N, z_q, length):
    """``B[f, d, k, p]`` for f = v0, phi, lag fields and d = 0, 1 from the
    forms :func:`assemble` accepts (see there)."""
    if B is None:
        B = basis_values(basis_kind, N, z_q, length, derivatives=1)
    B = np.asarray(B, dtype=float)
    if B.ndim == 3:
        B = np.stack([B[:2]] * 3)
    elif B.shape[0] == 2:
        B = np.stack([B[0, :2], B[1, :2], B[1, :2]])
    return np.ascontiguousarray(B[:, :2])


#: powers of the flow speed in the Wagner strip loads (``SPEED_POWER``)
SPEED_POWERS = (0, 1, 2)


def wagner_by_speed_power(basis_kind, N, length, z_q, w_q, b_q, a_q, lift_slope_q, sweep=0.0,
                          density=1.225, B=None, weights=None, powers=SPEED_POWERS, coefficients=None):
    """The Wagner operators split by the power of the flow speed: ``parts[d]``
    such that the operators of :func:`assemble` (``model = "wagner"``) at a
    speed ``U`` uniform over the strips are ``sum_d U^d parts[d]``, exactly.

    Every term coefficient is homogeneous in U (``SPEED_POWER`` of the
    generated kernel, from SymPy: apparent mass ``U^0``, circulatory damping
    and lag decay ``U^1``, circulatory stiffness ``U^2``; thesis 3-23..3-31,
    4-49..4-51), so the parts are the kernel's sums at ``U = 1`` sorted by
    power, from one quadrature.  ``weights`` (default ``w_q``) replaces the
    quadrature weights of the sums (``w r^2``: the ``Omega^2 r^2`` part of a
    rotating blade's ``U^2``); ``E`` keeps the Gram matrices of ``w_q``.
    ``powers``: the parts returned (in that order).  ``coefficients``: the
    kernel's distinct coefficients at U = 1 on these strips
    (``aero_wagner.coefficients_at_points``), if already computed; they do
    not depend on the weights, which enter the sums only."""
    from twbgen_generated import aero_wagner
    z_q = np.asarray(z_q, dtype=float)
    npts = z_q.size
    arr = functools.partial(_per_point, npts=npts)
    w_q, b_q, a_q, cl_q = map(arr, (w_q, b_q, a_q, lift_slope_q))
    w_sum = w_q if weights is None else arr(weights)
    B = _field_basis(B, basis_kind, N, z_q, length)
    N = B.shape[2]
    sinL, cosL = math.sin(sweep), math.cos(sweep)
    c = aero_wagner.coefficients_at_points(w_sum, density, b_q, np.ones(npts), a_q, cl_q, sinL, cosL) \
        if coefficients is None else coefficients
    outs = {d: _zero_operators(N, len(aero_wagner.LAGS)) for d in powers}
    aero_wagner.assemble_by_speed_power(c, B, w_sum, np.ones(npts, bool), 0,
                                        [outs.get(d) for d in range(max(SPEED_POWERS) + 1)])
    gram = (B[2, 0] * w_q) @ B[2, 0].T
    E = lag_gram(gram, len(aero_wagner.LAGS))
    names = tuple(f"wagner.{n}" for n in aero_wagner.LAGS)
    comp = np.zeros(npts, bool)
    return [AeroOperators(N, names, *outs[d][:4], E, outs[d][7], *outs[d][4:7], comp) for d in powers]


def assemble(model, basis_kind, N, length, z_q, w_q, b_q, U_q, mach_q, a_q, lift_slope_q,
             sweep=0.0, density=1.225, mach_switch=0.3, B=None, compressible=None,
             indicial_functions="thesis"):
    """Aerodynamic operators for the Galerkin basis (see module docstring).

    Arguments per quadrature point ``z_q`` (weights ``w_q``): semi-chord
    ``b_q``, relative speed ``U_q`` (:func:`relative_speed`), local Mach
    number ``mach_q``, offset ``a_q``, effective lift slope ``lift_slope_q``
    (:func:`twbgen.aero.lift_slope.strip_lift_slopes`).  ``sweep`` in radians.
    ``B`` overrides the basis values (``basis_values(basis_kind, N, z_q, length, 1)``):
    either ``B[d, k, p]`` for every field, or per field ``B[f, d, k, p]`` with
    f = v0, phi and optionally the lag fields (default: phi's); a rigid-shear
    structure expands ``v0`` in slope-clamped functions.
    On compressible strips the kernel's slope factor is
    ``lift_slope * sqrt(1 - M^2)`` (the indicial asymptote holds ``1/sqrt(1-M^2)``).
    ``indicial_functions``: ``"thesis"`` (the thesis's procedure, valid for
    0.3 <= M <= 0.85; twelve lag fields as in 3-89) or ``"exact"`` (fitted to
    Possio's theory, :mod:`twbgen.aero.fitted`, valid for 0 <= M <= 0.85; the
    redundant pairs of lag fields merged, :meth:`AeroOperators.merged`).
    The case-file default is ``"exact"`` (``aero.indicial_functions``).
    """
    if model not in MODELS:
        raise CaseError(f"aero.model = {model!r}: expected one of {MODELS}")
    z_q = np.asarray(z_q, dtype=float)
    npts = z_q.size
    arr = functools.partial(_per_point, npts=npts)
    w_q, b_q, U_q, mach_q, a_q, cl_q = map(arr, (w_q, b_q, U_q, mach_q, a_q, lift_slope_q))
    B = _field_basis(B, basis_kind, N, z_q, length)
    N = B.shape[2]
    used, comp = _models_at_points(model, npts, mach_q, mach_switch, compressible)
    if indicial_functions not in INDICIAL_FUNCTIONS:
        raise CaseError(f"aero.indicial_functions = {indicial_functions!r}: expected one of "
                        f"{INDICIAL_FUNCTIONS}")
    if comp.any() and indicial_functions == "exact":
        m_c = mach_q[comp]
        from twbgen.aero.fitted import MACH_MAX
        if not (m_c.max() <= MACH_MAX + 1e-12 and m_c.min() >= 0.0):
            raise CaseError(
                f"aero.model = {model!r}: local Mach numbers {m_c.min():.3g}..{m_c.max():.3g} "
                f"leave the indicial range [0, {MACH_MAX}] of aero.indicial_functions = 'exact' "
                "(operating.speed / operating.mach / operating.omega / aero.speed_of_sound)")
    elif comp.any():
        lo, hi = indicial.MACH_RANGE
        m_c = mach_q[comp]
        if model == "mixed" and m_c.min() < lo:
            raise CaseError(
                f"aero.mach_switch = {mach_switch:g}: strips between it and Mach {lo} would use "
                f"the indicial model, valid only for {lo} <= M <= {hi}; set aero.mach_switch >= {lo}")
        if m_c.max() > hi or m_c.min() < lo:
            raise CaseError(
                f"aero.model = {model!r}: local Mach numbers {m_c.min():.3g}..{m_c.max():.3g} "
                f"leave the indicial range [{lo}, {hi}] (operating.speed / operating.mach / "
                "operating.omega / aero.speed_of_sound)")
    kernels = _kernels() if used else {}
    lag_names = tuple(f"{m}.{n}" for m in used for n in kernels[m][1])
    Ma, Ca, Ka, G, S2, S1, S0, Lam = _zero_operators(N, len(lag_names))
    sinL, cosL = math.sin(sweep), math.cos(sweep)
    lag0 = 0
    for m in used:
        fn, lags = kernels[m]
        active = comp.copy() if m == "indicial" else ~comp
        if m == "indicial":
            A, lam = leading_edge_coefficients(mach_q, active, indicial_functions)
            factor = cl_q * np.sqrt(np.clip(1.0 - mach_q ** 2, 0.0, None))
            fn(B, w_q, density, b_q, U_q, a_q, np.ascontiguousarray(factor), sinL, cosL, A, lam,
               active, lag0, Ma, Ca, Ka, G, S2, S1, S0, Lam)
        else:
            fn(B, w_q, density, b_q, U_q, a_q, cl_q, sinL, cosL,
               active, lag0, Ma, Ca, Ka, G, S2, S1, S0, Lam)
        lag0 += len(lags)
    gram = (B[2, 0] * w_q) @ B[2, 0].T
    E = lag_gram(gram, len(lag_names))
    ops = AeroOperators(N, lag_names, Ma, Ca, Ka, G, E, Lam, S2, S1, S0, comp)
    return _final_lags(ops, used, indicial_functions)


def _models_at_points(model, npts, mach_q, mach_switch, compressible):
    """``(models used, compressible[p])`` of :func:`assemble`."""
    if model == "none":
        used = ()
    elif model == "mixed":
        used = ("wagner", "indicial")
    else:
        used = (model,)
    if model == "indicial":
        comp = np.ones(npts, dtype=bool)
    elif model == "mixed":
        # ``compressible`` fixes the regions (the thesis's switch point from a
        # first incompressible solution); by default they follow the Mach number
        comp = (mach_q > mach_switch) if compressible is None else np.asarray(compressible, dtype=bool)
    else:
        comp = np.zeros(npts, dtype=bool)
    return used, comp


def _final_lags(ops, used, indicial_functions):
    """The lag fields :func:`assemble` keeps (linear in the operators: a
    selection, and for the exact functions the merging of twin fields)."""
    if "indicial" in used and indicial_functions == "thesis":
        keep = [n for n in ops.lag_names if not n.startswith("indicial.")
                or int(n.split(".")[1].split("_")[0][1:]) <= 3]
        ops = _drop_idle_lags(ops, set(keep))
    elif "indicial" in used:
        ops = ops.merged()
    return ops


def assemble_derivative(model, N, z_q, w_q, b_q, U_q, mach_q, a_q, lift_slope_q, direction, B,
                        sweep=0.0, density=1.225, mach_switch=0.3, compressible=None,
                        indicial_functions="thesis"):
    """The exact derivative of :func:`assemble` (same arguments; ``B`` as
    :func:`assemble` uses it, ``B[f, d, k, p]`` for f = v0, phi, lag fields)
    along ``direction = (d density, d b_q, d U_q, d a_q, d lift_slope_q,
    d sweep)`` (scalars or per point, ``None`` for no change; the local Mach
    numbers, hence the indicial coefficients and the strips' models, held).

    The operators are linear in the distinct term coefficients ``c`` of the
    kernels (``assemble_terms``), so their derivative is ``assemble_terms(dc)``
    with ``dc`` from the generated coefficient derivatives
    (``twbgen_generated.aero_<model>_derivatives``, exact); ``E`` (the lag
    fields' Gram matrices) does not depend on the strips.  Returns an
    :class:`AeroOperators` of derivatives."""
    from twbgen_generated import (aero_indicial, aero_indicial_derivatives, aero_wagner,
                                  aero_wagner_derivatives)
    kernels = {"wagner": (aero_wagner, aero_wagner_derivatives),
               "indicial": (aero_indicial, aero_indicial_derivatives)}
    z_q = np.asarray(z_q, dtype=float)
    npts = z_q.size
    arr = functools.partial(_per_point, npts=npts)
    w_q, b_q, U_q, mach_q, a_q, cl_q = map(arr, (w_q, b_q, U_q, mach_q, a_q, lift_slope_q))
    B = np.ascontiguousarray(np.asarray(B, dtype=float)[:, :2])
    N = B.shape[2]
    used, comp = _models_at_points(model, npts, mach_q, mach_switch, compressible)
    d_rho, d_b, d_U, d_a, d_cl, d_sweep = direction
    sinL, cosL = math.sin(sweep), math.cos(sweep)
    d_sin = None if d_sweep is None else cosL * np.asarray(d_sweep, dtype=float)
    d_cos = None if d_sweep is None else -sinL * np.asarray(d_sweep, dtype=float)
    lag_names = tuple(f"{m}.{n}" for m in used for n in kernels[m][0].LAGS)
    Ma, Ca, Ka, G, S2, S1, S0, Lam = _zero_operators(N, len(lag_names))
    lag0 = 0
    for m in used:
        base, der = kernels[m]
        active = comp.copy() if m == "indicial" else ~comp
        if m == "indicial":
            A, lam = leading_edge_coefficients(mach_q, active, indicial_functions)
            root = np.sqrt(np.clip(1.0 - mach_q ** 2, 0.0, None))
            d_factor = None if d_cl is None else np.asarray(d_cl, dtype=float) * root
            dc = der.coefficients_derivative_at_points(w_q, density, b_q, U_q, a_q, cl_q * root, sinL, cosL, A, lam,
                                                       (d_rho, d_b, d_U, d_a, d_factor, d_sin, d_cos))
        else:
            dc = der.coefficients_derivative_at_points(w_q, density, b_q, U_q, a_q, cl_q, sinL, cosL,
                                                       (d_rho, d_b, d_U, d_a, d_cl, d_sin, d_cos))
        base.assemble_terms(dc, B, w_q, active, lag0, (Ma, Ca, Ka, G, S2, S1, S0, Lam))
        lag0 += len(base.LAGS)
    E = np.zeros_like(Lam)
    ops = AeroOperators(N, lag_names, Ma, Ca, Ka, G, E, Lam, S2, S1, S0, comp)
    return _final_lags(ops, used, indicial_functions)


def strip_inputs(case, z_q):
    """Per-point strip data of a loaded case (``twbgen.load_case``) at ``z_q``:
    ``dict(b_q, U_q, mach_q, a_q, lift_slope_q, sweep, density, mach_switch)``.

    Semi-chord from ``case.semi_chord_at`` (box width with taper, or the
    sections table, or ``[aero].semi_chord``); ``a`` from
    ``structure.sections.a`` when given, else ``[aero].a``; relative speed
    ``[operating].speed`` for a fixed wing (``omega = 0``), otherwise
    ``U_r = sqrt(inflow^2 + (omega (hub_radius + z))^2)``; local Mach number
    ``U / speed_of_sound``; lift slope by ``[aero].lift_slope`` per point
    (:func:`twbgen.aero.lift_slope.strip_lift_slopes`, with the case's aspect
    ratio and sweep).
    """
    from twbgen.aero.lift_slope import strip_lift_slopes
    z_q = np.asarray(z_q, dtype=float)
    length = case.structure.length
    eta = z_q / length
    aero, op = case.aero, case.operating
    b_q = np.asarray(case.semi_chord_at(eta), dtype=float) * np.ones_like(z_q)
    sec = case.structure.sections
    if sec is not None and getattr(sec, "a", None) is not None:
        a_q = np.interp(eta, sec.stations, sec.a)
    else:
        a_q = np.full_like(z_q, aero.a)
    if op.omega:
        U_q = relative_speed(z_q, op.inflow, op.omega, op.hub_radius)
    else:
        U_q = relative_speed(z_q, speed=op.speed)
    mach_q = U_q / aero.speed_of_sound
    sweep = math.radians(aero.sweep_deg)
    from twbgen.aero.validity import compressible_mask
    comp = compressible_mask(case, z_q, mach_q)
    cl = (strip_lift_slopes(aero.lift_slope, mach_q, comp, case.aspect_ratio(), sweep)
          if aero.model != "none" else np.zeros_like(z_q))
    return dict(b_q=b_q, U_q=U_q, mach_q=mach_q, a_q=a_q, lift_slope_q=cl, sweep=sweep,
                density=aero.density, mach_switch=aero.mach_switch,
                indicial_functions=aero.indicial_functions)


def assemble_case(case, z_q, w_q, B=None):
    """:func:`assemble` with everything taken from a loaded case (model,
    basis, N from ``[solver]``, strip data from :func:`strip_inputs`)."""
    s = case.solver
    return assemble(case.aero.model, s.basis, s.trial_functions, case.structure.length,
                    z_q, w_q, B=B, **strip_inputs(case, z_q))
