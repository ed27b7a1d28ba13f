"""Geometrically nonlinear terms of the equations of motion (thesis 4.1,
4-16..4-48; Appendix E as a structural cross-check only).

Derived, not transcribed: the nonlinear generalized strains ``D1..D8`` of
``derive.kinematics`` (2-87..2-90) carry ``sin(phi)``, ``cos(phi)`` and
products of derivatives.  With every field scaled by an amplitude ``eps``:

* ``sin(phi) -> phi - phi^3/6``, ``cos(phi) -> 1 - phi^2/2`` (the first
  omitted term is of order 5 in ``D``, i.e. order >= 5 in the energy);
* ``V = 1/2 D^T A D = V2 + V3 + V4 + O(eps^5)``; ``V2`` is the quadratic
  form of the linear stiffness (``derive.energy``), ``V3`` and ``V4`` are new;
* the internal generalized forces are the gradients with respect to the field
  symbols: ``dV3/dx_a`` (quadratic in the fields) and ``dV4/dx_a`` (cubic).
  In the weak form (Hamilton, 2-36, extended Galerkin: nothing integrated by
  parts) the Galerkin force on trial function ``k`` of field ``f`` is
  ``int sum_d dV/d(f_d) psi_k^(d) dz``.

Inertia and centrifugal potential.  The in-plane rigid rotation of the
section makes ``|v|^2`` and ``U_z^2 + V_z^2`` nonlinear in ``phi`` only
through terms weighted by the section's first moments (``first_x``,
``first_y``) or by the rotation speed ``Omega``: for a non-rotating section
whose mass centre lies on the reference axis (every box) the kinetic energy
and the centrifugal potential are exactly quadratic.  Otherwise their eps^3
and eps^4 parts (:func:`graded_inertia_lagrangian`) give, by Lagrange's
equations (:func:`inertia_forces`), the propeller moment, nonlinear Coriolis
forces, a state-dependent mass and velocity-squared forces, tabulated by
signature in :func:`inertia_force_terms` (docs/nonlinear.md section 1).
"""
from __future__ import annotations

import functools

import sympy as sp

from derive import energy, kinematics, weak_form

EPS = sp.Symbol("epsilon", positive=True)
ORDER = 4          # energy kept to eps^4: quadratic + cubic forces


def _series_trig(expr, cos_quartic=False):
    """``sin(phi_0)``, ``cos(phi_0)`` by their Taylor polynomials to phi^3
    (``cos_quartic``: ``cos`` to phi^4).

    In the strains sin and cos multiply displacement derivatives, so the
    first omitted terms are of order >= 5.  In the inertia the section
    positions multiply ``sin(phi)`` and ``1 - cos(phi)`` at order zero
    (``U = u0 - Y sin(phi) - X (1 - cos(phi))``), so the phi^4 term of ``cos``
    reaches the eps^4 energy: cut at phi^2, the propeller-moment energy
    ``1/2 Omega^2 (I_xx cos^2 + I_yy sin^2)`` would get the quartic
    coefficient of ``cos^2`` as 1/4 instead of 1/3."""
    ph = energy.field_symbols()[0]["phi"][0]
    cos = 1 - ph**2 / 2 + (ph**4 / 24 if cos_quartic else 0)
    return expr.subs({sp.sin(ph): ph - ph**3 / 6, sp.cos(ph): cos})


def strains_in_symbols(expanded=True):
    """``D1..D8`` in field symbols; trig expanded to phi^3 when ``expanded``."""
    D = [energy.to_symbols(e) for e in kinematics.generalized_strains()]
    return [sp.expand(_series_trig(d)) if expanded else d for d in D]


def _graded(expr, variables, top):
    """``{k: part of total degree k}`` of a polynomial in ``variables``."""
    scaled = sp.expand(expr.subs({v: EPS * v for v in variables}, simultaneous=True))
    poly = sp.Poly(scaled, EPS)
    return {k: sp.expand(poly.coeff_monomial(EPS**k)) for k in range(top + 1)}


@functools.lru_cache(maxsize=None)
def graded_strain_energy(axial_free=True):
    """``{2: V2, 3: V3, 4: V4}`` of ``1/2 D^T A D`` (all six unknowns,
    general ``a_ij``).  Built order by order from the graded strains,
    ``V_n = 1/2 sum_{o1+o2=n} D^(o1)T A D^(o2)``, so no term above eps^4 is
    ever formed.  ``axial_free=False`` (unknowns without ``w0``) drops the
    stretching ``(u0'^2 + v0'^2)/2`` of ``D1``: the axial displacement the
    model does not carry is taken to relieve it (free tip, no axial load),
    instead of a spurious membrane stiffening of order ``a11``."""
    values, _ = energy.field_symbols()
    variables = [s for f in values for s in values[f]]
    D = strains_in_symbols()
    parts = [_graded(d, variables, ORDER) for d in D]
    if not axial_free:
        parts[0] = {k: (v if k == 1 else sp.Integer(0)) for k, v in parts[0].items()}
    A = energy.STIFFNESS
    out = {}
    for n in range(2, ORDER + 1):
        total = sp.Integer(0)
        for o1 in range(1, n):
            o2 = n - o1
            for i in range(8):
                for j in range(8):
                    if parts[i][o1] != 0 and parts[j][o2] != 0:
                        total += A[i, j] * parts[i][o1] * parts[j][o2]
        out[n] = sp.expand(total / 2)
    return out


def variant_by_name(name):
    return next(v for v in weak_form.VARIANTS if v.name == name)


def variant_symbols(variant):
    """``[(field index in variant, derivative, symbol)]`` of the field values."""
    values, _ = energy.field_symbols()
    return [(i, k, values[f][k]) for i, f in enumerate(variant.fields)
            for k in range(energy.MAX_DERIVATIVE + 1)]


@functools.lru_cache(maxsize=None)
def variant_energy(variant_name):
    """``{2, 3, 4: V_n}`` in the variant's unknowns (rigid shear: ``theta_x =
    -v0'``, ``theta_y = -u0'``; dropped unknowns zero)."""
    variant = variant_by_name(variant_name)
    red = weak_form._reduction(variant)
    graded = graded_strain_energy(axial_free="w0" in variant.fields)
    return {n: sp.expand(v.subs(red)) for n, v in graded.items()}


def _monomial_terms(expr, syms):
    """``[(indices (sorted, with repeats), coefficient)]`` of a homogeneous
    polynomial in ``syms``: ``expr = sum coeff * prod syms[idx]``."""
    if expr == 0:
        return []
    poly = sp.Poly(expr, *syms)
    terms = []
    for exps, coeff in poly.terms():
        idx = tuple(i for i, e in enumerate(exps) for _ in range(e))
        terms.append((idx, sp.expand(coeff)))
    return sorted(terms, key=lambda t: t[0])


@functools.lru_cache(maxsize=None)
def force_terms(variant_name):
    """Nonlinear generalized forces of a variant as term tables.

    Returns ``(symbols, quadratic, cubic)``; ``symbols`` lists ``(field,
    derivative)`` of the field symbols that occur; ``quadratic`` entries are
    ``(a, (b, c), coeff)`` meaning ``dV3/dx_a`` contains ``coeff x_b x_c``
    (``b <= c``), ``cubic`` entries ``(a, (b, c, d), coeff)`` for ``dV4/dx_a``.
    Indices refer to ``symbols``.
    """
    variant = variant_by_name(variant_name)
    V = variant_energy(variant_name)
    allsyms = variant_symbols(variant)
    used = set().union(V[3].free_symbols, V[4].free_symbols, V[2].free_symbols)
    table = [(f, d, s) for f, d, s in allsyms if s in used]
    syms = [s for _, _, s in table]
    quadratic, cubic = [], []
    for a, s in enumerate(syms):
        for idx, c in _monomial_terms(sp.diff(V[3], s), syms):
            quadratic.append((a, idx, c))
        for idx, c in _monomial_terms(sp.diff(V[4], s), syms):
            cubic.append((a, idx, c))
    return tuple((f, d) for f, d, _ in table), tuple(quadratic), tuple(cubic)


# ---------------------------------------------------------------------------
# Inertia and centrifugal nonlinearity (thesis 2-49..2-66 carried to eps^4;
# the Omega terms of 4-16..4-48)
# ---------------------------------------------------------------------------

# Signatures of the inertia force terms: (number of displacement factors,
# velocity factors, acceleration factors).  Order 2 forces come from T3,
# order 3 from T4 (plus the centrifugal potential's parts).
INERTIA_SIGNATURES = ((2, 0, 0), (3, 0, 0), (1, 1, 0), (2, 1, 0), (0, 2, 0), (1, 2, 0),
                      (1, 0, 1), (2, 0, 1))
R0Z = sp.Symbol("R0z", real=True)     # R_0 + z, the hub offset plus span position


def section_displacements():
    """``(U, V, W)`` of a section point (2-1) and its position symbols."""
    Xc, Yc, Xw, Yw, om = energy._section_positions()
    q, _ = energy.field_symbols()
    ph = q["phi"][0]
    U = q["u0"][0] - Yc * sp.sin(ph) - Xc * (1 - sp.cos(ph))
    V = q["v0"][0] + Xc * sp.sin(ph) - Yc * (1 - sp.cos(ph))
    W = q["w0"][0] + Xw * q["theta_y"][0] + Yw * q["theta_x"][0] - om * q["phi"][1]
    return (U, V, W), (Xc, Yc)


@functools.lru_cache(maxsize=None)
def graded_inertia_lagrangian():
    """``{3: L3, 4: L4}``: the eps^3 and eps^4 parts of ``T - V_c`` per unit
    span, integrated over the section (general first moments, rotation
    ``Omega`` about the rotating y axis).

    ``T = 1/2 int rho |v|^2 dA``, ``v = dR/dt + Omega y x R``,
    ``R = (X + U, Y + V, R_0 + z + W)`` (2-49..2-62, as ``derive.energy``);
    ``V_c = 1/2 cf int rho (U_z^2 + V_z^2) dA`` (2-63..2-66).  The hub term
    ``R0z`` is kept here: it multiplies total time derivatives only and must
    drop out of the forces (checked in :func:`inertia_forces`)."""
    (U, V, W), (Xc, Yc) = section_displacements()
    Om = energy.Omega
    vel = (energy.rate(U) + Om * (R0Z + W), energy.rate(V), energy.rate(W) - Om * (Xc + U))
    T = _series_trig(sum(c**2 for c in vel) / 2, cos_quartic=True)
    q, _ = energy.field_symbols()
    # d/dz of the in-plane displacements (they depend on u0, v0, phi only)
    Uz = sp.diff(U, q["u0"][0]) * q["u0"][1] + sp.diff(U, q["phi"][0]) * q["phi"][1]
    Vz = sp.diff(V, q["v0"][0]) * q["v0"][1] + sp.diff(V, q["phi"][0]) * q["phi"][1]
    Vc = _series_trig(energy.cf * (Uz**2 + Vz**2) / 2, cos_quartic=True)
    variables = energy.all_field_symbols()
    graded = _graded(sp.expand(T - Vc), variables, 6)
    return {n: sp.expand(energy._integrate_over_section(graded[n])) for n in (3, 4)}


def acceleration_symbol(rate_symbol):
    """``f_tk -> f_ttk``: the second time derivative of a field symbol."""
    return sp.Symbol(str(rate_symbol).replace("_t", "_tt", 1), real=True)


@functools.lru_cache(maxsize=None)
def inertia_forces(variant_name):
    """``{2: F2, 3: F3}``, ``F_n[a]``: the nonlinear inertia force conjugate
    to field symbol ``a`` of the variant, Lagrange's
    ``d/dt dL/d(x_a') - dL/dx_a`` of ``L_{n+1}`` (Hamilton's principle 2-36
    integrated by parts in time only; moved to the left-hand side like the
    internal elastic force ``dV/dx_a``).  Keys of ``F_n`` are
    ``(field index, derivative)``; the rigid-shear reduction is applied to
    ``L`` first, so the forces are conjugate to the variant's own unknowns."""
    variant = variant_by_name(variant_name)
    red = weak_form._reduction(variant)
    values, rates = energy.field_symbols()
    table = [(i, k, values[f][k], rates[f][k], acceleration_symbol(rates[f][k]))
             for i, f in enumerate(variant.fields) for k in range(energy.MAX_DERIVATIVE + 1)]

    def dt(expr):
        return sum(sp.diff(expr, x) * xd + sp.diff(expr, xd) * xdd for _, _, x, xd, xdd in table)
    out = {}
    for n, lag in graded_inertia_lagrangian().items():
        L = sp.expand(lag.subs(red))
        forces = {}
        for i, k, x, xd, _ in table:
            F = sp.expand(dt(sp.diff(L, xd)) - sp.diff(L, x))
            if R0Z in F.free_symbols:
                raise AssertionError(f"hub term left in the inertia force of {x}: {F}")
            if F != 0:
                forces[(i, k)] = F
        out[n - 1] = forces
    return out


@functools.lru_cache(maxsize=None)
def inertia_force_terms(variant_name):
    """Inertia force term tables of a variant.

    Returns ``(symbols, terms)``: ``symbols`` lists the ``(field, derivative)``
    of the field symbols that occur (as displacement, velocity or
    acceleration); ``terms[signature]`` lists ``(a, disp, vel, acc, coeff)``:
    the force on symbol ``a`` contains ``coeff * prod x[disp] * prod
    x'[vel] * prod x''[acc]`` (index tuples sorted)."""
    variant = variant_by_name(variant_name)
    values, rates = energy.field_symbols()
    full = [(i, k) for i in range(len(variant.fields)) for k in range(energy.MAX_DERIVATIVE + 1)]
    syms = {key: (values[variant.fields[key[0]]][key[1]], rates[variant.fields[key[0]]][key[1]])
            for key in full}
    syms = {key: (x, xd, acceleration_symbol(xd)) for key, (x, xd) in syms.items()}
    forces = inertia_forces(variant_name)
    used = set()
    for F in forces.values():
        for key, expr in F.items():
            used.add(key)
            used |= {k for k, trio in syms.items() if set(trio) & expr.free_symbols}
    table = [key for key in full if key in used]
    flat = [s for key in table for s in syms[key]]
    terms = {sig: [] for sig in INERTIA_SIGNATURES}
    for order, F in forces.items():
        for key, expr in F.items():
            a = table.index(key)
            poly = sp.Poly(expr, *flat)
            for exps, coeff in poly.terms():
                groups = ([], [], [])
                for j, e in enumerate(exps):
                    groups[j % 3].extend([j // 3] * e)
                sig = tuple(len(g) for g in groups)
                if sum(sig) != order or sig not in terms:
                    raise AssertionError(f"unexpected inertia term {sig} of order {order}")
                terms[sig].append((a, tuple(groups[0]), tuple(groups[1]), tuple(groups[2]), sp.expand(coeff)))
    return tuple(table), {sig: tuple(sorted(v, key=lambda t: t[:4])) for sig, v in terms.items()}
