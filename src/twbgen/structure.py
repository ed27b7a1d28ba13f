"""Structural operators of a case: section properties along the span and the
generated Galerkin assembly (``twbgen_generated.structure_*``).

``structural_model(case)`` returns M, G, K for the unknowns the case carries
(``[structure].dofs`` and shear deformability).  Section properties are
evaluated at the Gauss points, so taper, pretwist and tabulated properties
vary along the span exactly as the quadrature sees them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from twbgen.basis import _leggauss, basis_values, gauss_points
from twbgen.errors import CaseError
from twbgen_generated.structure_assembly import INERTIA_INDEX as _I
from twbgen_generated.structure_assembly import INERTIA_NAMES
from twbgen_generated.structure_assembly import STRAIN_INDEX as _D

# Stand-in for "rigid" when a tabulated stiffness is absent on a variant that
# still carries the corresponding strain (only extension and edge bending,
# whose unknowns the flap-torsion model drops anyway).
_RIGID = 1.0e6


@dataclass
class StructuralModel:
    """Assembled structural operators of one case at one rotation speed."""
    variant: str
    fields: tuple
    trial_functions: int
    basis: str
    length: float
    omega: float
    M: np.ndarray
    G: np.ndarray
    K: np.ndarray
    z: np.ndarray        # quadrature points
    w: np.ndarray        # quadrature weights
    B: np.ndarray        # basis values B[f, d, k, p] per unknown f
    a: np.ndarray        # section stiffness a[p, 8, 8]
    inertia: np.ndarray  # inertia integrals [p, 13]
    cf: np.ndarray | None = None   # centrifugal stress T(z)/m(z) at the points (m^2/s^2)

    def at_omega(self, omega: float, spun: "StructuralModel") -> "StructuralModel":
        """The model at rotor speed ``omega`` from this one (at rest) and
        ``spun`` (the same case at 1 rad/s): the Coriolis matrix is linear and
        the rotational stiffness (centrifugal stress included) quadratic in
        Omega, so this is exact."""
        import dataclasses
        if self.omega != 0.0 or spun.omega != 1.0:
            raise ValueError("at_omega needs the models at 0 and 1 rad/s")
        return dataclasses.replace(self, omega=float(omega), G=omega * spun.G,
                                   K=self.K + omega**2 * (spun.K - self.K),
                                   cf=None if spun.cf is None else omega**2 * spun.cf)

    def field_slice(self, name: str) -> slice:
        i = self.fields.index(name)
        n = self.trial_functions
        return slice(i * n, (i + 1) * n)


def conditioning_hint(basis: str, trial_functions: int) -> str:
    """What to change when a mass matrix fails its Cholesky factorization:
    the monomials z^i are nearly linearly dependent beyond about ten terms
    (Hilbert-like Gram matrix), so with solver.basis = 'monomial' that is
    the usual cause."""
    if basis == "monomial":
        return (f" (solver.basis = 'monomial' with solver.trial_functions = {trial_functions} is ill-conditioned: "
                "monomials beyond about 10 terms are nearly dependent in floating point; use "
                "solver.basis = 'legendre' or fewer trial functions)")
    return ""


def variant_of(case) -> str:
    """Which generated kernel serves the case's unknowns."""
    st = case.structure
    shear = st.shear_deformable
    if st.sections is not None:
        s = st.sections
        flap = s.GA_flap is not None or s.stiffness_6x6 is not None
        edge = s.GA_edge is not None or s.stiffness_6x6 is not None
        if st.dofs == "all" and flap != edge:
            raise CaseError("structure.sections.GA_flap/GA_edge: give both shear stiffnesses or neither "
                            "(the six-unknown model is shear deformable in both planes or in none)")
        shear = shear and flap and (edge or st.dofs == "flap-torsion")
    if st.dofs == "all":
        return "all_shear" if shear else "all_rigid"
    return "ft_shear" if shear else "ft_rigid"


def box_sections(case, z):
    """``a[p, 8, 8]`` and inertia ``[p, len(INERTIA_NAMES)]`` of the box at points ``z``:
    width, height linearly tapered (2-119), pretwist ``beta0 z / L``."""
    from twbgen_generated import structure_section as gen
    box, mat, L = case.structure.box, case.structure.material, case.structure.length
    section = gen.box_section_cas if box.layup == "CAS" else gen.box_section_cus
    eta = z / L
    # ply angle and thickness per point ([structure.box.regions] if given); the
    # generated section functions evaluate all points at once
    theta, h = np.radians(box.ply_angle_deg_at(eta)), box.wall_thickness_at(eta)
    l = box.width * (1.0 - eta * (1.0 - box.width_taper))
    d = box.height * (1.0 - eta * (1.0 - box.height_taper))
    beta = math.radians(box.pretwist_tip_deg) * eta
    materials = (mat.E1, mat.E2, mat.G12, mat.G13, mat.G23, mat.nu12, mat.density)
    geometry = [np.asarray(x, dtype=float) for x in (theta, h, l, d, beta)]
    if z.size and all(x.ndim == 0 or bool((x == x.flat[0]).all()) for x in geometry):
        # a uniform box: one section on plain floats (the generated function's
        # cost is its operation count, not the number of points)
        a, inertia = section(*(float(x.flat[0]) for x in geometry), *materials)
        return np.repeat(a[None], z.size, axis=0).reshape(np.shape(z) + a.shape), \
            np.repeat(inertia[None], z.size, axis=0).reshape(np.shape(z) + inertia.shape)
    return section(*(np.broadcast_to(x, np.shape(z)) for x in geometry), *materials)


def tabulated_sections(case, z, coupling=True):
    """``a`` and inertia from the ``sections`` tables at ``z`` (linear
    interpolation between stations), in the principal axes rotated by the
    structural twist.  Flap = bending about x (a55, strain D5), edge =
    bending about y (a44), torsion a66, coupling a56, shears a33 (flap) and
    a22 (edge), extension a11.  The chordwise cg offset is the first moment
    ``first_x``, which couples plunge and twist through inertia.  The section
    x axis points to the leading edge (so that positive twist ``phi`` is nose
    up, the aerodynamic convention): a mass centre *behind* the reference
    axis has ``first_x = -m cg_offset``."""
    from twbgen_generated import structure_section as gen
    s, L = case.structure.sections, case.structure.length
    eta = z / L

    def col(values, default=0.0):
        if values is None:
            return np.full(z.size, default)
        return np.interp(eta, s.stations, values)

    twist_angle = np.radians(col(s.twist_deg))
    if s.stiffness_6x6 is not None:
        # full 6x6 law at the reference axis (derive/timoshenko.py), in the
        # section axes rotated by the structural twist
        from twbgen.timoshenko_tables import sections_at
        a0, inertia0 = sections_at(s.stations, s.stiffness_6x6, s.mass_6x6, eta)
        return gen.rotate_section(a0, inertia0, twist_angle)
    mass = col(s.mass)
    a0 = np.zeros((z.size, len(_D), len(_D)))
    ext, ch_shear, fl_shear = _D["extension"], _D["chordwise_shear"], _D["flapwise_shear"]
    ch_bend, fl_bend, twist = _D["chordwise_bending"], _D["flapwise_bending"], _D["twist_rate"]
    a0[:, ch_shear, ch_shear] = col(s.GA_edge, 1.0)
    a0[:, fl_shear, fl_shear] = col(s.GA_flap, 1.0)
    a0[:, ch_bend, ch_bend] = col(s.EI_edge, 1.0) if s.EI_edge is not None else col(s.EI_flap) * _RIGID
    a0[:, fl_bend, fl_bend] = col(s.EI_flap)
    a0[:, twist, twist] = col(s.GJ)
    a0[:, fl_bend, twist] = a0[:, twist, fl_bend] = col(s.flap_twist_coupling)
    if s.regions is not None and coupling:
        # [structure.sections.regions]: a56 = c_r sqrt(EI_flap GJ) (|c_r| < 1)
        c_r = s.regions.flap_twist_coefficient[s.region_of(eta)]
        a0[:, fl_bend, twist] = a0[:, twist, fl_bend] = c_r * coupling_scale(a0)
    a0[:, ext, ext] = col(s.EA) if s.EA is not None else col(s.EI_flap) * _RIGID
    inertia0 = np.zeros((z.size, len(INERTIA_NAMES)))
    inertia0[:, _I["mass"]] = mass
    inertia0[:, _I["first_x"]] = -mass * col(s.cg_offset)
    flap_i, edge_i, tors = col(s.flap_inertia), col(s.edge_inertia), col(s.torsional_inertia)
    # torsion uses the polar moment about the reference axis; its split into
    # in-plane xx/yy only matters for the centrifugal (propeller) term.
    inertia0[:, _I["plane_yy"]] = np.minimum(flap_i, tors)
    inertia0[:, _I["plane_xx"]] = tors - inertia0[:, _I["plane_yy"]]
    inertia0[:, _I["rot_yy"]] = flap_i
    inertia0[:, _I["rot_xx"]] = edge_i
    return gen.rotate_section(a0, inertia0, twist_angle)


def tabulated_section_derivative(case, z, table=None, region=None):
    """Exact ``(da, dinertia)`` at ``z`` of the tabulated sections with respect
    to the scale factor ``s`` of ``table`` (``T -> s T`` at s = 1) or to the
    coupling coefficient of ``region`` ([structure.sections.regions]).  The
    sections are linear in each table except through the region coupling
    ``a56 = c sqrt(EI_flap GJ)``, so the linear part is ``f(2 T) - f(T)``
    without the coupling and the coupling adds ``c sqrt(EI_flap GJ) / 2`` for
    the EI_flap or GJ scale; both rotated by the structural twist (linear)."""
    from twbgen_generated import structure_section as gen
    s, L = case.structure.sections, case.structure.length
    eta = z / L
    fl_bend, twist = _D["flapwise_bending"], _D["twist_rate"]
    twist_angle = np.radians(np.interp(eta, s.stations, s.twist_deg)) if s.twist_deg is not None \
        else np.zeros(z.size)
    if s.stiffness_6x6 is not None:
        # the 6x6 map (interpolation entry by entry, derive/timoshenko.py) is
        # linear in K and in M: the derivative is the map of dK, dM
        from twbgen.timoshenko_tables import sections_at
        dK, dM = six_by_six_derivative(s, table)
        a0, i0 = sections_at(s.stations, dK, dM, eta)
        return gen.rotate_section(a0, i0, twist_angle)
    if table is not None:
        # the doubled table on a copy of the case, not re-validated (doubling
        # e.g. the mass can leave the range the loader accepts, m cg^2 < I)
        import dataclasses
        doubled_sections = dataclasses.replace(s, **{table: 2.0 * np.asarray(getattr(s, table), dtype=float)})
        doubled = dataclasses.replace(case, structure=dataclasses.replace(case.structure,
                                                                          sections=doubled_sections))
        a1, i1 = tabulated_sections(doubled, z, coupling=False)
        a0, i0 = tabulated_sections(case, z, coupling=False)
        da, di = a1 - a0, i1 - i0
        if s.regions is None or table not in ("EI_flap", "GJ"):
            return da, di
        weight = 0.5 * s.regions.flap_twist_coefficient[s.region_of(eta)]
    else:
        da, di = np.zeros((z.size, len(_D), len(_D))), np.zeros((z.size, len(INERTIA_NAMES)))
        weight = (s.region_of(eta) == region).astype(float)
    # the coupling term in the section axes, then rotated by the twist
    a_local = np.zeros_like(da)
    scale = np.sqrt(np.interp(eta, s.stations, s.EI_flap) * np.interp(eta, s.stations, s.GJ))
    a_local[:, fl_bend, twist] = a_local[:, twist, fl_bend] = weight * scale
    dc, _ = gen.rotate_section(a_local, np.zeros_like(di), twist_angle)
    return da + dc, di


# Strain direction of each stiffness table in the BeamDyn 6x6 (1-2 shear, 3
# axial, 4 edge and 5 flap bending, 6 torsion; case._FROM_6X6): on a case
# with full 6x6 tables, scaling "EI_flap" by s means K -> D K D with
# D = diag(1, .., sqrt(s), .., 1), which scales K55 by s, keeps the coupling
# coefficients K5j / sqrt(K55 Kjj) and the positive definiteness.
DIRECTION_6X6 = {"GA_flap": 0, "GA_edge": 1, "EA": 2, "EI_edge": 3, "EI_flap": 4, "GJ": 5}


def scaled_six_by_six(sections, table, factor):
    """``(stiffness_6x6, mass_6x6)`` upper triangles per station with the
    scale ``factor`` applied to ``table`` (``stiffness_6x6``, ``mass_6x6``
    or a direction of :data:`DIRECTION_6X6`)."""
    from twbgen.timoshenko_tables import full_to_upper, upper_to_full
    K = [upper_to_full(row) for row in sections.stiffness_6x6]
    M = [upper_to_full(row) for row in sections.mass_6x6]
    if table == "stiffness_6x6":
        K = [factor * k for k in K]
    elif table == "mass_6x6":
        M = [factor * m for m in M]
    else:
        d = np.ones(6)
        d[DIRECTION_6X6[table]] = math.sqrt(factor)
        K = [d[:, None] * k * d[None, :] for k in K]
    return [full_to_upper(k).tolist() for k in K], [full_to_upper(m).tolist() for m in M]


def six_by_six_derivative(sections, table):
    """``(dK, dM)`` upper triangles per station: the derivative of
    :func:`scaled_six_by_six` with respect to the factor at 1."""
    from twbgen.timoshenko_tables import full_to_upper, upper_to_full
    K = np.array([upper_to_full(row) for row in sections.stiffness_6x6])
    M = np.array([upper_to_full(row) for row in sections.mass_6x6])
    dK, dM = np.zeros_like(K), np.zeros_like(M)
    if table == "stiffness_6x6":
        dK = K
    elif table == "mass_6x6":
        dM = M
    else:
        i = DIRECTION_6X6[table]
        dK[:, i, :] += 0.5 * K[:, i, :]
        dK[:, :, i] += 0.5 * K[:, :, i]
    return np.array([full_to_upper(k) for k in dK]), np.array([full_to_upper(m) for m in dM])


def _explicit_tables(case, table, factor):
    """Overrides with ``table`` of the tabulated sections scaled by
    ``factor``.  Tables read from a blade file, or computed from a windIO
    layup, are all given in the case instead (a key may not come from both;
    a windIO case becomes the equivalent ``kind = "sections"`` case)."""
    from twbgen.case import _SECTION_TABLES
    sec = case.structure.sections
    if sec.stiffness_6x6 is not None:
        K, M = scaled_six_by_six(sec, table, factor)
        changed = {"stiffness_6x6": K, "mass_6x6": M}
    else:
        changed = {table: (factor * np.asarray(getattr(sec, table), dtype=float)).tolist()}
    if sec.file is None and case.structure.kind == "sections":
        return {f"structure.sections.{t}": v for t, v in changed.items()}
    out = {f"structure.sections.{t}": np.asarray(getattr(sec, t)).tolist()
           for t in _SECTION_TABLES if getattr(sec, t) is not None}
    out.update({f"structure.sections.{t}": v for t, v in changed.items()})
    if sec.stiffness_6x6 is not None:
        # scalar tables read off the 6x6 ones are derived again from them
        from twbgen.case import _FROM_6X6
        for t in _FROM_6X6:
            out.pop(f"structure.sections.{t}", None)
    out["structure.sections.file"] = None
    if case.structure.kind == "windio":
        from twbgen.case import SCHEMA
        # every structure.windio key unset (the layup is now in the tables)
        out.update({k: None for k in SCHEMA if k.startswith("structure.windio.")})
        out.update({"structure.kind": "sections", "structure.length": case.structure.length})
    return out


def coupling_scale(a0):
    """``sqrt(EI_flap GJ)`` per point of the unrotated section stiffness
    ``a0[p, 8, 8]``: the flap-twist stiffness per unit coupling coefficient."""
    fl_bend, twist = _D["flapwise_bending"], _D["twist_rate"]
    return np.sqrt(a0[:, fl_bend, fl_bend] * a0[:, twist, twist])


def centrifugal_stress(z, mass, omega, hub_radius, length, points=8):
    """``cf(z) = T(z) / m(z)``, ``T(z) = Omega^2 int_z^L m(r) (R0 + r) dr``
    (2-63; ``Omega^2 R(z)`` of 4-9 for a uniform beam).  ``mass`` is a callable
    giving m at spanwise points.  The integral is accumulated from the tip over
    the intervals between the (sorted) points, ``points`` Gauss points each."""
    if omega == 0.0:
        return np.zeros_like(z)
    return omega**2 * tension_per_omega2(z, mass, hub_radius, length, points) / mass(z)


def tension_per_omega2(z, mass, hub_radius, length, points=8):
    """``T(z) / Omega^2 = int_z^L m(r) (R0 + r) dr`` (linear in ``m``), from the
    tip over the intervals between the sorted points, ``points`` Gauss points each."""
    order = np.argsort(z)
    edges = np.append(z[order], length)
    r, wr = gauss_points(1.0, points)
    lo, hi = edges[:-1, None], edges[1:, None]
    rr = lo + (hi - lo) * r[None, :]
    pieces = ((hi - lo) * wr[None, :] * mass(rr.ravel()).reshape(rr.shape) * (hub_radius + rr)).sum(axis=1)
    tension = np.empty_like(z)
    tension[order] = np.cumsum(pieces[::-1])[::-1]
    return tension


def quadrature(case, N, points=None):
    """Spanwise Gauss points.  Tabulated sections are piecewise linear between
    stations, so they are integrated interval by interval (a kink inside a
    Gauss interval would cost accuracy and monotone convergence in N)."""
    L = case.structure.length
    if points:
        return gauss_points(L, int(points))
    P = max(2 * N + 4, 16)
    s = case.structure.sections
    box = case.structure.box
    if box is not None and box.regions is not None and len(box.regions.bounds) > 2:
        # piecewise-constant walls: integrate region by region as well
        edges = np.asarray(box.regions.bounds, dtype=float) * L
    elif s is None or (len(s.stations) <= 2 and (s.regions is None or len(s.regions.bounds) <= 2)):
        return gauss_points(L, P)
    else:
        # stations, and the bounds of piecewise-constant coupling regions
        edges = np.asarray(s.stations, dtype=float)
        if s.regions is not None:
            edges = np.union1d(edges, s.regions.bounds)
        edges = edges * L
    per = max(3, int(np.ceil(P / (edges.size - 1))))
    # gauss_points(b - a, per) + a on every interval at once (the same
    # operations, element by element)
    x, wx = _leggauss(per)
    half = 0.5 * (edges[1:] - edges[:-1])[:, None]
    z = (half * (x + 1.0) + edges[:-1, None]).ravel()
    w = (half * wx).ravel()
    return z, w


def section_properties(case, z):
    if case.structure.kind == "box":
        return box_sections(case, z)
    return tabulated_sections(case, z)


def section_mass(case, z):
    """Mass per unit length at ``z``: the mass column of
    :func:`section_properties` (a scalar, unchanged by the twist rotation),
    interpolated directly for plain ``sections`` tables instead of building
    every section there (the centrifugal tension integrates it at eight
    points per interval)."""
    s = case.structure.sections
    if case.structure.kind == "sections" and s is not None and s.stiffness_6x6 is None:
        return np.interp(z / case.structure.length, s.stations, s.mass)
    return section_properties(case, z)[1][:, _I["mass"]]


@dataclass(frozen=True)
class StructuralInputs:
    """What the structural assembly needs that does not depend on the rotor
    speed: quadrature, trial functions, section properties and the
    centrifugal tension per Omega^2 (:func:`structural_inputs`).
    :func:`assemble_structure` turns them into the operators at any Omega,
    the same operations as :func:`structural_model` (bit for bit)."""
    variant: str
    fields: tuple
    trial_functions: int
    basis: str
    length: float
    z: np.ndarray
    w: np.ndarray
    B: np.ndarray
    a: np.ndarray
    inertia: np.ndarray
    tension: np.ndarray | None   # T(z) / Omega^2 (tension_per_omega2); None: only Omega = 0
    mass: np.ndarray | None      # m(z) at the points


def structural_inputs(case, trial_functions=None, basis=None, quadrature_points=None,
                      rotating=True) -> StructuralInputs:
    """The rotor-speed independent inputs of :func:`structural_model`
    (not for a typical section); ``rotating`` false: for Omega = 0 only
    (the centrifugal tension is not computed)."""
    from twbgen_generated import structure_assembly as gen
    L = case.structure.length
    N = int(trial_functions or case.solver.trial_functions)
    kind = basis or case.solver.basis
    z, w = quadrature(case, N, quadrature_points)
    variant = variant_of(case)
    fields = gen.VARIANTS[variant]
    # A bending displacement whose rotation is its slope (rigid shear) needs
    # trial functions with zero slope at the clamp as well.
    slope_clamped = {"v0": "theta_x" not in fields, "u0": "theta_y" not in fields}
    B = np.stack([basis_values(kind, N, z, L, derivatives=2, clamped_slope=slope_clamped.get(f, False))
                  for f in fields])
    a, inertia = section_properties(case, z)

    def mass_at(r):
        return section_mass(case, r)
    tension = mass = None
    if rotating:
        tension, mass = tension_per_omega2(z, mass_at, case.operating.hub_radius, L), mass_at(z)
    return StructuralInputs(variant, fields, N, kind, L, z, w, B, a, inertia, tension, mass)


def _centrifugal_stress(inputs: StructuralInputs, omega: float):
    """:func:`centrifugal_stress` at ``omega`` with T / Omega^2 and m(z) computed once."""
    if omega != 0.0 and inputs.tension is None:
        raise ValueError("assemble_structure: inputs prepared for Omega = 0 only")
    return np.zeros_like(inputs.z) if omega == 0.0 else omega**2 * inputs.tension / inputs.mass


def _structural_model(inputs: StructuralInputs, omega: float, cf, M, G, K) -> "StructuralModel":
    return StructuralModel(inputs.variant, inputs.fields, inputs.trial_functions, inputs.basis, inputs.length,
                           omega, M, G, K, inputs.z, inputs.w, inputs.B, inputs.a, inputs.inertia, cf)


def assemble_structure(inputs: StructuralInputs, omega: float) -> "StructuralModel":
    """M, G, K at rotor speed ``omega`` from the prepared inputs."""
    from twbgen_generated import structure_assembly as gen
    omega = float(omega)
    cf = _centrifugal_stress(inputs, omega)
    M, G, K = getattr(gen, "assemble_" + inputs.variant)(inputs.B, inputs.w, inputs.a, inputs.inertia, cf, omega)
    return _structural_model(inputs, omega, cf, M, G, K)


def assemble_structures(inputs: StructuralInputs, omegas) -> list:
    """:func:`assemble_structure` at each rotor speed of ``omegas`` (bit for
    bit), the quadrature blocks that do not depend on Omega (mass, elastic
    stiffness) computed once for all (``assemble_<variant>_at``)."""
    from twbgen_generated import structure_assembly as gen
    omegas = [float(omega) for omega in omegas]
    cfs = [_centrifugal_stress(inputs, omega) for omega in omegas]
    operators = getattr(gen, "assemble_" + inputs.variant + "_at")(inputs.B, inputs.w, inputs.a, inputs.inertia,
                                                                    cfs, omegas)
    return [_structural_model(inputs, omega, cf, *MGK) for omega, cf, MGK in zip(omegas, cfs, operators)]


def structural_model(case, omega=None, trial_functions=None, basis=None, quadrature_points=None):
    """M, G, K of the case at rotation speed ``omega`` (default
    ``[operating].omega``)."""
    if case.structure.kind == "typical_section":
        from twbgen import typical_section
        return typical_section.structural_model(case, omega=omega)
    omega = float(case.operating.omega if omega is None else omega)
    inputs = structural_inputs(case, trial_functions, basis, quadrature_points, rotating=omega != 0.0)
    return assemble_structure(inputs, omega)
