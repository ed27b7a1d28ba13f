"""Case files: load, validate, override (the contract of docs/interface.md).

A case is a TOML file with the sections ``title``, ``[structure]``,
``[structure.box]``, ``[structure.material]``, ``[structure.sections]``,
``[aero]``, ``[operating]`` and ``[solver]``.  :func:`load_case` reads it,
applies dotted-key overrides (``{"operating.speed": 120.0}``), fills in the
documented defaults and validates everything.  Any problem raises
:class:`~twbgen.errors.CaseError` with a one-line message that names the file
and the dotted key, e.g.::

    case.toml: structure.box.wall_thickness: must be > 0, got -0.01

Nothing is silently clipped or guessed.

Defaults that are not plain constants
-------------------------------------
``aero.semi_chord``
    Default ``None`` = "not given".  For ``structure.kind = "box"`` it then
    means *the box width*: ``b(eta) = l(eta) = width (1 - eta (1 - width_taper))``
    (the box spans half the chord, formulation.md section 5).  An explicit value
    is used everywhere along the span (constant).  For ``kind = "sections"``
    the per-station table ``structure.sections.semi_chord`` or an explicit
    ``aero.semi_chord`` is required unless ``aero.model = "none"``.  Use
    :meth:`Case.semi_chord_at` and :meth:`Case.mean_semi_chord` to get the
    resolved values.
``aero.aspect_ratio``
    Default ``None`` = "not given", resolved by :meth:`Case.aspect_ratio`
    as ``2 L / (2 b_mean)`` = ``L / b_mean``: the span of the full wing made of
    the clamped half-wing and its mirror image, over the mean chord
    ``2 b_mean``.  Give it explicitly for a blade or any other convention.
``operating.speed`` / ``operating.mach``
    Give either.  If ``mach`` is given (alone, or ``> 0`` together with a
    consistent ``speed``), ``speed = mach * speed_of_sound``; otherwise
    ``speed`` (default 100 m/s) governs and
    ``mach = speed / speed_of_sound`` (a ``mach`` given alone governs even
    when it is 0, i.e. speed 0).  The attributes ``case.operating.speed``
    and ``case.operating.mach`` are always the consistent pair.  Giving both
    with inconsistent values in one file is an error; an override of one of
    them replaces the other (so a sweep over ``operating.speed`` works on a
    case file that states ``mach``).
``[structure.sections]`` optional tables
    Absent or empty -> ``None``; the meaning of ``None`` for each is in
    :data:`SCHEMA` (inertias, offsets, couplings and twist 0; stiffnesses
    rigid; ``semi_chord`` and ``a`` from ``[aero]``).

Public API
----------
``load_case(path, overrides=None) -> Case``, ``case_from_dict(data, ...)``,
``Case.with_overrides(mapping)`` / ``Case.replace(**{"dotted.key": v})``,
``Case.get(dotted)``, ``Case.to_dict()``, ``parse_override("K=V")``,
``parse_value(text)``, ``SCHEMA``, ``is_known_key(dotted)``,
``example_names()``, ``example_path(name)``, ``load_example(name, ...)``.
"""
from __future__ import annotations

import dataclasses
import difflib
import importlib.util
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from twbgen.errors import CaseError

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10 with tomli installed
    import tomli as _toml  # type: ignore[no-redef]

__all__ = [
    "SCHEMA", "SECTIONS", "Key", "Case", "Structure", "Box", "Regions", "Material", "Sections",
    "Aero", "Operating", "Solver", "load_case", "case_from_dict", "is_known_key",
    "is_known_section", "parse_override", "parse_value", "example_names",
    "example_path", "load_example", "REQUIRED",
]


# ---------------------------------------------------------------------------
# Schema
# ---------------------------------------------------------------------------

class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()
"""Sentinel default of a required key."""


@dataclass(frozen=True)
class Key:
    """One case-file key.

    ``type`` is one of ``"str"``, ``"float"``, ``"int"``, ``"bool"``,
    ``"table"`` (list of numbers), ``"lift_slope"`` (a choice string or a
    positive number) and ``"path"`` (a file name, relative to the case file).
    ``default`` is :data:`REQUIRED` or the value used when the key is absent
    (``None``: see ``doc``).  ``rule`` is the bound as text (``"> 0"``).
    """

    name: str
    type: str
    default: Any
    unit: str = ""
    doc: str = ""
    choices: tuple = ()
    rule: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def section(self) -> str:
        return self.name.rpartition(".")[0]

    @property
    def leaf(self) -> str:
        return self.name.rpartition(".")[2]


SECTIONS = ("structure", "structure.box", "structure.box.regions", "structure.material", "structure.sections",
            "structure.sections.regions", "structure.windio", "structure.typical_section", "aero", "operating", "solver")

_KEYS = [
    Key("title", "str", None, "", "free text; default: the case file's name"),
    # [structure]
    Key("structure.kind", "str", REQUIRED, "", "beam model", ("box", "sections", "windio", "typical_section")),
    Key("structure.length", "float", REQUIRED, "m", "clamped root (z = 0) to free tip", rule="> 0"),
    Key("structure.dofs", "str", "all", "",
        '"all" (u0 v0 w0 theta_x theta_y phi) | "flap-torsion" (v0 theta_x phi)',
        ("all", "flap-torsion")),
    Key("structure.shear_deformable", "bool", True, "",
        "false: Euler-Bernoulli/Vlasov limit (gamma_xz = gamma_yz = 0)"),
    # [structure.box]
    Key("structure.box.layup", "str", "CAS", "", "ply layup of the box walls", ("CAS", "CUS")),
    Key("structure.box.ply_angle_deg", "float", -75.0, "deg",
        "Librescu convention: from contour tangent s towards z; +-90 = along span", rule="in [-180, 180]"),
    Key("structure.box.width", "float", 0.757, "m", "l at the root, chordwise (x), between wall mid-lines", rule="> 0"),
    Key("structure.box.height", "float", 0.1, "m", "d at the root, flapwise (y), between wall mid-lines", rule="> 0"),
    Key("structure.box.wall_thickness", "float", 0.03, "m", "h", rule="> 0"),
    Key("structure.box.width_taper", "float", 1.0, "", "sigma_l = l_tip / l_root", rule="> 0"),
    Key("structure.box.height_taper", "float", 1.0, "", "sigma_d = d_tip / d_root", rule="> 0"),
    Key("structure.box.pretwist_tip_deg", "float", 0.0, "deg", "beta0; beta(z) = beta0 z / L",
        rule="in [-180, 180]"),
    # [structure.box.regions]: spanwise regions with their own ply angle / wall thickness (design per region)
    Key("structure.box.regions.bounds", "table", None, "",
        "region boundaries, fractions of length, strictly increasing, first 0 and last 1; None = one region"),
    Key("structure.box.regions.ply_angle_deg", "table", None, "deg",
        "one per region; None = structure.box.ply_angle_deg in every region"),
    Key("structure.box.regions.wall_thickness", "table", None, "m",
        "one per region; None = structure.box.wall_thickness in every region", rule="> 0"),
    # [structure.material]
    Key("structure.material.E1", "float", 206.8e9, "Pa", "fibre-direction modulus", rule="> 0"),
    Key("structure.material.E2", "float", 5.17e9, "Pa", "", rule="> 0"),
    Key("structure.material.E3", "float", 5.17e9, "Pa", "", rule="> 0"),
    Key("structure.material.G12", "float", 3.1e9, "Pa", "", rule="> 0"),
    Key("structure.material.G13", "float", 3.1e9, "Pa", "", rule="> 0"),
    Key("structure.material.G23", "float", 2.55e9, "Pa", "", rule="> 0"),
    Key("structure.material.nu12", "float", 0.25, "", "major Poisson ratio (nu21 = nu12 E2/E1)"),
    Key("structure.material.nu13", "float", 0.25, "", ""),
    Key("structure.material.nu23", "float", 0.25, "", ""),
    Key("structure.material.density", "float", 1528.0, "kg/m^3", "", rule="> 0"),
    # [structure.sections]
    Key("structure.sections.stations", "table", REQUIRED, "",
        "fractions of length, strictly increasing, first 0 and last 1"),
    Key("structure.sections.mass", "table", REQUIRED, "kg/m", "", rule="> 0"),
    Key("structure.sections.torsional_inertia", "table", REQUIRED, "kg m",
        "mass moment of inertia about the reference axis per unit length; > 0 (0 leaves twist without inertia)",
        rule=">= 0"),
    Key("structure.sections.flap_inertia", "table", None, "kg m",
        "rotary inertia about the chordwise axis; None = 0", rule=">= 0"),
    Key("structure.sections.edge_inertia", "table", None, "kg m",
        "rotary inertia about the flapwise axis; None = 0", rule=">= 0"),
    Key("structure.sections.cg_offset", "table", None, "m",
        "mass centre behind the reference axis; None = 0"),
    Key("structure.sections.EA", "table", None, "N", "None = inextensible", rule="> 0"),
    Key("structure.sections.EI_flap", "table", REQUIRED, "N m^2", "bending about x (out of chord plane)", rule="> 0"),
    Key("structure.sections.EI_edge", "table", None, "N m^2", "bending about y; None = rigid", rule="> 0"),
    Key("structure.sections.GJ", "table", REQUIRED, "N m^2", "", rule="> 0"),
    Key("structure.sections.GA_flap", "table", None, "N", "flapwise shear stiffness; None = rigid", rule="> 0"),
    Key("structure.sections.GA_edge", "table", None, "N", "None = rigid", rule="> 0"),
    Key("structure.sections.flap_twist_coupling", "table", None, "N m^2",
        "a56 bending-twist coupling; None = 0; a56^2 < EI_flap GJ"),
    Key("structure.sections.semi_chord", "table", None, "m", "None = [aero].semi_chord everywhere", rule="> 0"),
    Key("structure.sections.twist_deg", "table", None, "deg", "structural twist; None = 0"),
    Key("structure.sections.a", "table", None, "",
        "reference axis behind mid-chord in semi-chords; None = [aero].a", rule="in [-1, 1]"),
    Key("structure.sections.stiffness_6x6", "matrices", None, "SI",
        "per station the 21 upper-triangle entries (row by row) of the 6x6 Timoshenko stiffness at the reference "
        "axis, BeamDyn ordering (1-2 shear, 3 axial, 4-5 bending, 6 torsion; x1 flapwise, x2 towards the "
        "trailing edge); when given it governs the stiffness (the scalar stiffness tables are then ignored)"),
    Key("structure.sections.mass_6x6", "matrices", None, "SI",
        "per station the 21 upper-triangle entries of the 6x6 mass matrix (BeamDyn); with stiffness_6x6"),
    # [structure.sections.regions]: spanwise regions with their own bend-twist coupling (per-region design)
    Key("structure.sections.regions.bounds", "table", None, "",
        "region boundaries, fractions of length, strictly increasing, first 0 and last 1"),
    Key("structure.sections.regions.flap_twist_coefficient", "table", None, "",
        "one per region: flap-twist coupling a56 = c sqrt(EI_flap GJ) in the region (|c| < 1 keeps the "
        "stiffness positive definite); not with flap_twist_coupling or stiffness_6x6", rule="in (-1, 1)"),
    Key("structure.sections.file", "path", None, "",
        "blade property file with the tables (relative to the case file)"),
    # [structure.windio]
    Key("structure.windio.file", "path", None, "",
        "kind = windio: windIO blade/turbine file (relative to the case file); length, chord, twist, pitch "
        "axis and the section properties come from it"),
    Key("structure.windio.stations", "table", None, "",
        "span fractions of the computed sections (0 and 1 included); None = the chord grid of outer_shape_bem"),
    Key("structure.windio.geometry", "str", "wisdem", "",
        "section geometry convention: wisdem = airfoils interpolated in relative thickness (PCHIP), layers end "
        "with a step; sonata = airfoils blended linearly in span, SONATA's rounded layer drop-offs (how the "
        "published IEA 6x6 tables were computed)", ("wisdem", "sonata")),
    # [structure.typical_section]: pitch-plunge airfoil per unit span (twbgen.typical_section)
    Key("structure.typical_section.mass_ratio", "float", 100.0, "", "mu = m / (pi rho b^2)", rule="> 0"),
    Key("structure.typical_section.x_alpha", "float", 0.25, "",
        "mass centre aft of the elastic axis, semi-chords"),
    Key("structure.typical_section.r_alpha", "float", 0.5, "",
        "radius of gyration about the elastic axis, semi-chords", rule="> 0"),
    Key("structure.typical_section.frequency_ratio", "float", 0.2, "", "omega_h / omega_alpha", rule="> 0"),
    Key("structure.typical_section.omega_alpha", "float", 1.0, "rad/s", "uncoupled pitch frequency", rule="> 0"),
    Key("structure.typical_section.cubic_pitch", "float", 0.0, "",
        "K_alpha(alpha) = K_alpha (alpha + cubic_pitch alpha^3 + quintic_pitch alpha^5)"),
    Key("structure.typical_section.quintic_pitch", "float", 0.0, "", ""),
    Key("structure.typical_section.cubic_plunge", "float", 0.0, "", "K_h(h) = K_h (h + cubic_plunge h^3 / b^2)"),
    Key("structure.typical_section.damping_pitch", "float", 0.0, "", "viscous damping ratio", rule=">= 0"),
    Key("structure.typical_section.damping_plunge", "float", 0.0, "", "viscous damping ratio", rule=">= 0"),
    # [aero]
    Key("aero.model", "str", "wagner", "", "unsteady aerodynamics",
        ("none", "wagner", "indicial", "mixed")),
    Key("aero.density", "float", 1.225, "kg/m^3", "air density", rule="> 0"),
    Key("aero.speed_of_sound", "float", 340.3, "m/s", "", rule="> 0"),
    Key("aero.semi_chord", "float", None, "m",
        "b; None = box width l(eta) following the taper (kind = box)", rule="> 0"),
    Key("aero.a", "float", 0.3, "", "reference (shear) axis behind mid-chord, in semi-chords", rule="in [-1, 1]"),
    Key("aero.lift_slope", "lift_slope", "finite-span", "1/rad",
        '"finite-span" | "2d" | a positive number per radian', ("finite-span", "2d")),
    Key("aero.aspect_ratio", "float", None, "",
        "for lift_slope = finite-span; None = 2 L / (2 b_mean)", rule="> 0"),
    Key("aero.sweep_deg", "float", 0.0, "deg", "+ backward", rule="in (-90, 90)"),
    Key("aero.mach_switch", "float", 0.3, "", "mixed model: indicial where local Mach > mach_switch",
        rule="in (0, 1)"),
    Key("aero.switch_radius", "float", 0.0, "m",
        "mixed model, alternative to mach_switch: indicial strips beyond this distance from the "
        "blade root (thesis App. G2); 0 = use mach_switch", rule=">= 0"),
    Key("aero.indicial_functions", "str", "exact", "",
        "indicial model: fitted to exact subsonic theory (valid from M = 0) or the thesis's procedure",
        ("exact", "thesis")),
    # [operating]
    Key("operating.speed", "float", 100.0, "m/s", "freestream speed of a fixed wing", rule=">= 0"),
    Key("operating.mach", "float", 0.0, "", "alternative to speed (speed = mach * speed_of_sound)",
        rule="in [0, 1)"),
    Key("operating.omega", "float", 0.0, "rad/s", "rotation speed", rule=">= 0"),
    Key("operating.hub_radius", "float", 0.0, "m", "R0", rule=">= 0"),
    Key("operating.inflow", "float", 0.0, "m/s", "wind speed seen by a rotating blade", rule=">= 0"),
    # [solver]
    Key("solver.trial_functions", "int", 7, "", "N per unknown field", rule="in [1, 30]"),
    Key("solver.modes", "int", 7, "", "m, modes kept in the reduced model", rule=">= 1"),
    Key("solver.basis", "str", "legendre", "", "Galerkin trial functions", ("legendre", "monomial")),
]

SCHEMA: dict[str, Key] = {k.name: k for k in _KEYS}
"""Every case-file key by dotted name (type, default, unit, doc, choices, rule)."""

# Sweepable parameters of the command line (--vary) and their keys.
VARY_KEYS = {"speed": "operating.speed", "mach": "operating.mach",
             "omega": "operating.omega", "inflow": "operating.inflow"}


def is_known_key(dotted: str) -> bool:
    """True if ``dotted`` is a case-file key (a leaf, not a section)."""
    return dotted in SCHEMA


def is_known_section(dotted: str) -> bool:
    return dotted in SECTIONS


def _rule_ok(rule: str, x: float) -> bool:
    if not rule:
        return True
    if rule.startswith(">="):
        return x >= float(rule[2:])
    if rule.startswith(">"):
        return x > float(rule[1:])
    # "in [lo, hi)" style
    body = rule[3:].strip()
    lo_closed, hi_closed = body[0] == "[", body[-1] == "]"
    lo, hi = (float(t) for t in body[1:-1].split(","))
    return (x >= lo if lo_closed else x > lo) and (x <= hi if hi_closed else x < hi)


def _rule_text(rule: str) -> str:
    return "must be " + rule


# ---------------------------------------------------------------------------
# Result dataclasses
# ---------------------------------------------------------------------------

def _frozen_array(values) -> np.ndarray:
    a = np.array(values, dtype=float)
    a.setflags(write=False)
    return a


def region_index(regions, eta):
    """Index of the region (``regions.bounds``, fractions of the length)
    holding each ``eta``; 0 everywhere without regions.  A point on a bound
    belongs to the region outboard of it, the tip to the last region."""
    eta = np.asarray(eta, dtype=float)
    if regions is None:
        return np.zeros(eta.shape, dtype=int)
    return np.clip(np.searchsorted(regions.bounds, eta, side="right") - 1, 0, len(regions.bounds) - 2)


@dataclass(frozen=True)
class Box:
    """Single-cell rectangular thin-walled box (``kind = "box"``)."""
    layup: str
    ply_angle_deg: float
    width: float
    height: float
    wall_thickness: float
    width_taper: float
    height_taper: float
    pretwist_tip_deg: float

    def width_at(self, eta):
        """l(eta) = l_root (1 - eta (1 - sigma_l)), eta = z / L (eq. 2-119)."""
        return self.width * (1.0 - np.asarray(eta, dtype=float) * (1.0 - self.width_taper))

    def height_at(self, eta):
        """d(eta) = d_root (1 - eta (1 - sigma_d))."""
        return self.height * (1.0 - np.asarray(eta, dtype=float) * (1.0 - self.height_taper))

    regions: "Regions | None" = None

    def region_of(self, eta):
        """Index of the spanwise region holding each ``eta`` (0 without regions)."""
        return region_index(self.regions, eta)

    def ply_angle_deg_at(self, eta):
        """Ply angle per point: the region's, else ``ply_angle_deg``."""
        if self.regions is None or self.regions.ply_angle_deg is None:
            return np.full(np.shape(eta), self.ply_angle_deg)
        return self.regions.ply_angle_deg[self.region_of(eta)]

    def wall_thickness_at(self, eta):
        """Wall thickness per point: the region's, else ``wall_thickness``."""
        if self.regions is None or self.regions.wall_thickness is None:
            return np.full(np.shape(eta), self.wall_thickness)
        return self.regions.wall_thickness[self.region_of(eta)]


@dataclass(frozen=True, eq=False)
class Regions:
    """``[structure.box.regions]``: piecewise-constant ply angle and wall
    thickness between ``bounds`` (fractions of length)."""
    bounds: np.ndarray
    ply_angle_deg: np.ndarray | None
    wall_thickness: np.ndarray | None


@dataclass(frozen=True)
class Material:
    """Orthotropic lamina (axis 1 along the fibres)."""
    E1: float
    E2: float
    E3: float
    G12: float
    G13: float
    G23: float
    nu12: float
    nu13: float
    nu23: float
    density: float

    @property
    def nu21(self) -> float:
        return self.nu12 * self.E2 / self.E1

    @property
    def nu31(self) -> float:
        return self.nu13 * self.E3 / self.E1

    @property
    def nu32(self) -> float:
        return self.nu23 * self.E3 / self.E2


_SECTION_TABLES = ("stations", "mass", "torsional_inertia", "flap_inertia", "edge_inertia",
                   "cg_offset", "EA", "EI_flap", "EI_edge", "GJ", "GA_flap", "GA_edge",
                   "flap_twist_coupling", "semi_chord", "twist_deg", "a", "stiffness_6x6", "mass_6x6")


@dataclass(frozen=True)
class Sections:
    """Spanwise property tables (``kind = "sections"``), linear interpolation
    in ``stations`` (fractions of the length).  Optional tables are ``None``
    when absent or empty; see :data:`SCHEMA` for what ``None`` means."""
    stations: np.ndarray
    mass: np.ndarray
    torsional_inertia: np.ndarray
    EI_flap: np.ndarray
    GJ: np.ndarray
    flap_inertia: np.ndarray | None = None
    edge_inertia: np.ndarray | None = None
    cg_offset: np.ndarray | None = None
    EA: np.ndarray | None = None
    EI_edge: np.ndarray | None = None
    GA_flap: np.ndarray | None = None
    GA_edge: np.ndarray | None = None
    flap_twist_coupling: np.ndarray | None = None
    semi_chord: np.ndarray | None = None
    twist_deg: np.ndarray | None = None
    a: np.ndarray | None = None
    stiffness_6x6: np.ndarray | None = None   # (stations, 21): upper triangles, BeamDyn ordering
    mass_6x6: np.ndarray | None = None
    file: Path | None = None
    regions: "SectionRegions | None" = None   # [structure.sections.regions]

    def region_of(self, eta):
        """Index of the coupling region holding each ``eta`` (0 without regions)."""
        return region_index(self.regions, eta)

    def interp(self, name: str, eta):
        """Table ``name`` linearly interpolated at ``eta`` (fraction of length).
        Raises ``KeyError`` if that optional table is not given."""
        table = getattr(self, name)
        if table is None:
            raise KeyError(f"structure.sections.{name} is not given")
        return np.interp(eta, self.stations, table)


@dataclass(frozen=True, eq=False)
class SectionRegions:
    """``[structure.sections.regions]``: a piecewise-constant bend-twist
    coupling coefficient ``c`` between ``bounds`` (fractions of length); the
    section's flap-twist stiffness is ``a56 = c sqrt(EI_flap GJ)`` there."""
    bounds: np.ndarray
    flap_twist_coefficient: np.ndarray


@dataclass(frozen=True)
class TypicalSection:
    """Pitch-plunge airfoil per unit span (``kind = "typical_section"``)."""
    mass_ratio: float
    x_alpha: float
    r_alpha: float
    frequency_ratio: float
    omega_alpha: float
    cubic_pitch: float
    quintic_pitch: float
    cubic_plunge: float
    damping_pitch: float
    damping_plunge: float


@dataclass(frozen=True)
class Structure:
    kind: str
    length: float
    dofs: str
    shear_deformable: bool
    box: Box | None          # kind = "box"
    material: Material | None  # kind = "box"
    sections: Sections | None  # kind = "sections" (and "windio": the computed tables)
    windio: "WindIO | None" = None   # kind = "windio"
    typical_section: "TypicalSection | None" = None  # kind = "typical_section"


@dataclass(frozen=True)
class WindIO:
    """``kind = "windio"``: the windIO file and the stations of the computed sections."""
    file: Path
    stations: np.ndarray | None = None
    geometry: str = "wisdem"


@dataclass(frozen=True)
class Aero:
    model: str
    density: float
    speed_of_sound: float
    semi_chord: float | None   # None: box width (see module doc)
    a: float
    lift_slope: str | float    # "finite-span" | "2d" | number per radian
    aspect_ratio: float | None  # None: 2 L / (2 b_mean)
    sweep_deg: float
    mach_switch: float
    switch_radius: float = 0.0        # > 0: mixed model switches at this z instead of mach_switch
    indicial_functions: str = "exact"  # "exact" | "thesis"


@dataclass(frozen=True)
class Operating:
    speed: float   # always consistent with mach: speed = mach * speed_of_sound
    mach: float
    omega: float
    hub_radius: float
    inflow: float


@dataclass(frozen=True)
class Solver:
    trial_functions: int
    modes: int
    basis: str


@dataclass(frozen=True, eq=False)
class Case:
    """A validated case.  Build with :func:`load_case`; derive variants with
    :meth:`with_overrides` (never mutate)."""
    title: str
    path: Path | None
    structure: Structure
    aero: Aero
    operating: Operating
    solver: Solver
    # The explicitly given values (flat, dotted keys) after overrides: the
    # source from which variants are re-validated.
    _given: Mapping[str, Any] = dataclasses.field(repr=False, default_factory=dict)
    _source: str = dataclasses.field(repr=False, default="<case>")
    _overridden: frozenset = dataclasses.field(repr=False, default=frozenset())

    # -- variants ----------------------------------------------------------
    def with_overrides(self, overrides: Mapping[str, Any] | None) -> "Case":
        """A new, re-validated Case with dotted-key overrides applied
        (a value ``None`` restores the key's default)."""
        given = _apply_overrides(dict(self._given), overrides or {}, self._source)
        base_dir = self.path.parent if self.path is not None else None
        # Overrides outside [structure] (an operating point, aerodynamic or
        # solver keys) leave the validated structure as it is: it is reused,
        # not rebuilt (no blade or windIO file read again).
        same = overrides and not any(k == "structure" or k.startswith("structure.") for k in overrides)
        return _build(given, self._source, self.path, base_dir,
                      overridden=set(overrides or {}) | set(self._overridden),
                      structure=self.structure if same else None)

    def replace(self, **dotted) -> "Case":
        """``case.replace(**{"operating.speed": 120.0})``: same as
        :meth:`with_overrides`."""
        return self.with_overrides(dotted)

    # -- access ------------------------------------------------------------
    def get(self, dotted: str):
        """Value of a dotted key (``"structure.box.ply_angle_deg"``)."""
        if dotted == "title":
            return self.title
        if not is_known_key(dotted):
            raise CaseError(f"{self._source}: {dotted}: unknown key{_suggest(dotted)}")
        obj: Any = self
        for part in dotted.split("."):
            if obj is None:
                return None
            obj = getattr(obj, part)
        return obj

    def to_dict(self) -> dict:
        """Nested plain-Python dict of every key (defaults filled in; arrays
        as lists; ``None`` for absent optional values)."""
        out: dict = {"title": self.title}
        for key in SCHEMA:
            if key == "title":
                continue
            value = self.get(key)
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, Path):
                value = str(value)
            section, _, leaf = key.rpartition(".")
            if key.startswith("structure.box.") and self.structure.box is None:
                continue
            if key.startswith("structure.material.") and self.structure.material is None:
                continue
            if key.startswith("structure.sections.") and self.structure.kind != "sections":
                continue
            if key.startswith("structure.windio.") and self.structure.kind != "windio":
                continue
            if key == "structure.length" and self.structure.kind == "windio":
                continue
            if key.startswith("structure.typical_section.") and self.structure.typical_section is None:
                continue
            node = out
            for part in section.split("."):
                node = node.setdefault(part, {})
            node[leaf] = value
        return out

    # -- resolved defaults -------------------------------------------------
    def semi_chord_at(self, eta):
        """Aerodynamic semi-chord b (m) at eta = z / L (see module doc)."""
        eta = np.asarray(eta, dtype=float)
        s = self.structure.sections
        if s is not None and s.semi_chord is not None:
            return np.interp(eta, s.stations, s.semi_chord)
        if self.aero.semi_chord is not None:
            return np.full_like(eta, self.aero.semi_chord) if eta.ndim else float(self.aero.semi_chord)
        if self.structure.box is not None:
            b = self.structure.box.width_at(eta)
            return b if eta.ndim else float(b)
        raise CaseError(f"{self._source}: aero.semi_chord: required for structure.kind = 'sections'")

    def mean_semi_chord(self) -> float:
        """Span-averaged semi-chord (the constant b of the U/b factor)."""
        s = self.structure.sections
        if s is not None and s.semi_chord is not None:
            return float(np.trapezoid(s.semi_chord, s.stations)
                         if hasattr(np, "trapezoid") else np.trapz(s.semi_chord, s.stations))
        if self.aero.semi_chord is not None:
            return float(self.aero.semi_chord)
        if self.structure.box is not None:
            return float(self.structure.box.width * (1.0 + self.structure.box.width_taper) / 2.0)
        raise CaseError(f"{self._source}: aero.semi_chord: required for structure.kind = 'sections'")

    def aspect_ratio(self) -> float:
        """aero.aspect_ratio, or the default 2 L / (2 b_mean)."""
        if self.aero.aspect_ratio is not None:
            return float(self.aero.aspect_ratio)
        return float(self.structure.length / self.mean_semi_chord())

    def __repr__(self):
        return f"Case(title={self.title!r}, path={str(self.path) if self.path else None!r})"


# ---------------------------------------------------------------------------
# Loading
# ---------------------------------------------------------------------------

def _suggest(dotted: str) -> str:
    section, _, leaf = dotted.rpartition(".")
    pool = [k.leaf for k in _KEYS if k.section == section] + \
           [s.rpartition(".")[2] for s in SECTIONS if s.rpartition(".")[0] == section]
    close = difflib.get_close_matches(leaf, pool, n=1, cutoff=0.6)
    if close:
        return f" (did you mean '{section + '.' if section else ''}{close[0]}'?)"
    close = difflib.get_close_matches(dotted, list(SCHEMA), n=1, cutoff=0.75)
    if close:
        return f" (did you mean '{close[0]}'?)"
    return ""


def _flatten(data: Mapping, source: str, prefix: str = "") -> dict:
    """Nested TOML tables -> {dotted key: value}, rejecting unknown keys."""
    flat: dict = {}
    for k, v in data.items():
        dotted = f"{prefix}{k}"
        if dotted in SECTIONS:
            if not isinstance(v, Mapping):
                raise CaseError(f"{source}: {dotted}: must be a table ([{dotted}]), got {_show(v)}")
            flat.update(_flatten(v, source, dotted + "."))
        elif dotted in SCHEMA:
            if v is None:  # only from Python dicts (to_dict()): absent
                continue
            if isinstance(v, Mapping):
                raise CaseError(f"{source}: {dotted}: expected a value, got a table")
            flat[dotted] = v
        else:
            raise CaseError(f"{source}: {dotted}: unknown key{_suggest(dotted)}")
    return flat


def _show(v) -> str:
    if isinstance(v, str):
        return f"the string {v!r}"
    if isinstance(v, bool):
        return f"the boolean {str(v).lower()}"
    if isinstance(v, Mapping):
        return "a table"
    if isinstance(v, (list, tuple)):
        return "a list"
    return repr(v)


def _apply_overrides(given: dict, overrides: Mapping[str, Any], source: str) -> dict:
    for key in overrides:
        if not isinstance(key, str) or not is_known_key(key):
            what = "is a section, not a key" if key in SECTIONS else f"unknown key{_suggest(str(key))}"
            raise CaseError(f"{source}: {key}: {what} (in the overrides)")
    # speed and mach are alternatives: overriding one replaces the other.
    if "operating.speed" in overrides and "operating.mach" not in overrides:
        given.pop("operating.mach", None)
    if "operating.mach" in overrides and "operating.speed" not in overrides:
        given.pop("operating.speed", None)
    for key, value in overrides.items():
        if value is None:  # back to the documented default
            given.pop(key, None)
            continue
        if isinstance(value, np.ndarray):
            value = value.tolist()
        elif isinstance(value, np.generic):
            value = value.item()
        given[key] = value
    return given


def parse_value(text: str):
    """A ``--set`` value: a TOML value (``-60``, ``true``, ``"indicial"``,
    ``[0, 1]``); anything that is not valid TOML is taken as a bare string
    (``indicial``)."""
    try:
        return _toml.loads(f"v = {text}")["v"]
    except _toml.TOMLDecodeError:
        return text.strip()


def parse_override(text: str) -> tuple[str, Any]:
    """``"KEY=VALUE"`` -> ``(key, value)``; an unknown key -> CaseError."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise CaseError(f"--set {text}: expected KEY=VALUE, e.g. --set operating.speed=120")
    if not is_known_key(key):
        what = "is a section, not a key" if key in SECTIONS else f"unknown key{_suggest(key)}"
        raise CaseError(f"--set {key}: {what}")
    return key, parse_value(value)


def load_case(path, overrides: Mapping[str, Any] | None = None) -> Case:
    """Read, override and validate the case file ``path``."""
    path = Path(path)
    source = str(path)
    if path.exists() and not path.is_file():
        what = "a directory" if path.is_dir() else "not a regular file (a FIFO, device or socket)"
        raise CaseError(f"{source}: is {what}, not a case file")
    try:
        text = path.read_bytes()
    except FileNotFoundError:
        raise CaseError(f"{source}: no such case file") from None
    except OSError as exc:
        raise CaseError(f"{source}: cannot read: {exc.strerror or exc}") from None
    try:
        data = _toml.loads(text.decode("utf-8"))
    except UnicodeDecodeError:
        raise CaseError(f"{source}: not a UTF-8 text file") from None
    except _toml.TOMLDecodeError as exc:
        raise CaseError(f"{source}: not valid TOML: {exc}") from None
    return case_from_dict(data, overrides, source=source, path=path.resolve())


def case_from_dict(data: Mapping, overrides: Mapping[str, Any] | None = None, *,
                   source: str = "<case>", path: Path | None = None) -> Case:
    """Validate a nested dict shaped like the TOML file (same rules as
    :func:`load_case`).  ``source`` names the origin in error messages."""
    given = _flatten(data, source)
    given = _apply_overrides(given, overrides or {}, source)
    base_dir = path.parent if path is not None else None
    return _build(given, source, path, base_dir, overridden=set(overrides or {}))


# ---------------------------------------------------------------------------
# Validation and construction
# ---------------------------------------------------------------------------

class _Checker:
    def __init__(self, given: Mapping, source: str, overridden: set):
        self.given = given
        self.source = source
        self.overridden = overridden

    def fail(self, key: str, message: str):
        origin = " (value from an override)" if key in self.overridden else ""
        raise CaseError(f"{self.source}: {key}: {message}{origin}")

    def value(self, key: str):
        spec = SCHEMA[key]
        if key not in self.given:
            if spec.required:
                self.fail(key, "required key is missing")
            default = spec.default
            return list(default) if isinstance(default, (list, tuple)) else default
        raw = self.given[key]
        return getattr(self, "_" + spec.type)(spec, raw)

    # -- type converters ------------------------------------------------------
    def _number(self, spec: Key, raw, what="a number"):
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            self.fail(spec.name, f"expected {what}, got {_show(raw)}")
        x = float(raw)
        if not math.isfinite(x):
            self.fail(spec.name, f"must be finite, got {raw}")
        return x

    def _float(self, spec: Key, raw):
        x = self._number(spec, raw)
        if not _rule_ok(spec.rule, x):
            self.fail(spec.name, f"{_rule_text(spec.rule)}, got {_fmt(raw)}")
        return x

    def _int(self, spec: Key, raw):
        if isinstance(raw, bool) or not isinstance(raw, int):
            self.fail(spec.name, f"expected an integer, got {_show(raw)}")
        if not _rule_ok(spec.rule, raw):
            self.fail(spec.name, f"{_rule_text(spec.rule)}, got {raw}")
        return int(raw)

    def _bool(self, spec: Key, raw):
        if not isinstance(raw, bool):
            self.fail(spec.name, f"expected true or false, got {_show(raw)}")
        return raw

    def _str(self, spec: Key, raw):
        if not isinstance(raw, str):
            self.fail(spec.name, f"expected a string, got {_show(raw)}")
        if spec.choices and raw not in spec.choices:
            close = difflib.get_close_matches(raw, spec.choices, n=1, cutoff=0.5)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            self.fail(spec.name, f"must be one of {_choices(spec.choices)}, got {raw!r}{hint}")
        return raw

    def _path(self, spec: Key, raw):
        if not isinstance(raw, str) or not raw.strip():
            self.fail(spec.name, f"expected a file name, got {_show(raw)}")
        return raw

    def _lift_slope(self, spec: Key, raw):
        if isinstance(raw, str):
            return self._str(spec, raw)
        if isinstance(raw, bool) or not isinstance(raw, (int, float)):
            self.fail(spec.name, f"expected {_choices(spec.choices)} or a positive number, got {_show(raw)}")
        x = float(raw)
        if not (math.isfinite(x) and x > 0):
            self.fail(spec.name, f"a number must be > 0 (per radian), got {_fmt(raw)}")
        return x

    def _matrices(self, spec: Key, raw):
        """Per station a list of the 21 upper-triangle entries of a symmetric 6x6."""
        if not isinstance(raw, (list, tuple)):
            self.fail(spec.name, f"expected a list (one entry per station) of 21 numbers, got {_show(raw)}")
        out = []
        for i, row in enumerate(raw):
            if not isinstance(row, (list, tuple)) or len(row) != 21:
                self.fail(spec.name, f"entry {i}: expected the 21 upper-triangle entries of a 6x6 matrix, "
                          f"got {_show(row)}")
            vals = []
            for j, item in enumerate(row):
                if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
                    self.fail(spec.name, f"entry {i}, value {j}: expected a finite number, got {_show(item)}")
                vals.append(float(item))
            out.append(vals)
        return out

    def _table(self, spec: Key, raw):
        if not isinstance(raw, (list, tuple)):
            self.fail(spec.name, f"expected a list of numbers, got {_show(raw)}")
        values = []
        for i, item in enumerate(raw):
            if isinstance(item, bool) or not isinstance(item, (int, float)):
                self.fail(spec.name, f"entry {i}: expected a number, got {_show(item)}")
            x = float(item)
            if not math.isfinite(x):
                self.fail(spec.name, f"entry {i}: must be finite, got {item}")
            if not _rule_ok(spec.rule, x):
                self.fail(spec.name, f"entry {i}: {_rule_text(spec.rule)}, got {_fmt(item)}")
            values.append(x)
        return values


def _fmt(x) -> str:
    return repr(x) if not isinstance(x, float) else f"{x:g}"


def _choices(choices) -> str:
    return " | ".join(repr(c) for c in choices)


def _keys_by_section():
    """The schema's keys grouped by their section, in schema order: built
    once at import (the schema is fixed), so that each case build looks its
    sections' keys up instead of scanning every key's name again."""
    sections: dict[str, list[str]] = {}
    for k in SCHEMA:
        sections.setdefault(SCHEMA[k].section, []).append(k)
    return {section: tuple(keys) for section, keys in sections.items()}


_SECTION_KEYS = _keys_by_section()


def _section_keys(section: str):
    """The keys of ``section`` in schema order (``()`` if it has none)."""
    return _SECTION_KEYS.get(section, ())


_SECTION_LEAVES = {section: tuple((k, SCHEMA[k].leaf) for k in keys) for section, keys in _SECTION_KEYS.items()}


def _section_values(c, section: str) -> dict:
    """``{leaf: value}`` of the keys of ``section`` (checked by ``c``), in
    schema order: the keyword arguments of the section's dataclass."""
    return {leaf: c.value(k) for k, leaf in _SECTION_LEAVES.get(section, ())}


def _build(given: Mapping, source: str, path: Path | None, base_dir: Path | None,
           overridden: set, structure: "Structure | None" = None) -> Case:
    """The validated Case of ``given``.  ``structure``: the already validated
    structure of these ``structure.*`` values (:meth:`Case.with_overrides`
    of other keys), used as it is."""
    c = _Checker(given, source, overridden)

    title = c.value("title")
    if title is None:
        title = Path(source).stem if path is not None else source

    kind = c.value("structure.kind")
    windio_notes = []
    original_given = dict(given)
    if structure is not None:
        pass
    elif kind == "windio":
        given, length, windio_notes = _windio_given(c, given, base_dir)
        c = _Checker(given, source, overridden)
    elif kind == "typical_section" and "structure.length" not in given:
        length = 1.0      # a typical section is per unit span: no length (1 m if not given)
    else:
        length = c.value("structure.length")
    if structure is not None:   # validated already: used as it is
        length, dofs, sections = structure.length, structure.dofs, structure.sections
        shear = structure.shear_deformable
    else:
        dofs = c.value("structure.dofs")
        shear = c.value("structure.shear_deformable")

        box = material = sections = typical = None
        present = {s: any(k.startswith(s + ".") for k in given)
                   for s in ("structure.box", "structure.material", "structure.sections", "structure.windio",
                             "structure.typical_section")}
        if kind != "windio" and present["structure.windio"]:
            c.fail(next(k for k in given if k.startswith("structure.windio.")), f"given, but structure.kind = {kind!r}")
        if kind != "typical_section" and present["structure.typical_section"]:
            key = next(k for k in given if k.startswith("structure.typical_section."))
            c.fail(key, f"given, but structure.kind = {kind!r} (the table is for kind = 'typical_section')")
        if kind == "typical_section":
            for sec in ("structure.box", "structure.material", "structure.sections"):
                if present[sec]:
                    key = next(k for k in given if k.startswith(sec + "."))
                    c.fail(key, "given, but structure.kind = 'typical_section' (give [structure.typical_section])")
            typical = TypicalSection(**_section_values(c, "structure.typical_section"))
            if not typical.x_alpha ** 2 < typical.r_alpha ** 2:
                c.fail("structure.typical_section.x_alpha", f"x_alpha^2 must be < r_alpha^2 = {typical.r_alpha ** 2:g} "
                       f"(positive definite mass), got x_alpha = {typical.x_alpha:g}")
        elif kind == "box":
            if present["structure.sections"]:
                key = next(k for k in given if k.startswith("structure.sections."))
                c.fail(key, "given, but structure.kind = 'box' (a box takes [structure.box] and [structure.material])")
            box = Box(**_section_values(c, "structure.box"),
                      regions=_build_regions(c))
            material = Material(**_section_values(c, "structure.material"))
            _check_material(c, material)
            _check_box_geometry(c, box, length)
        else:
            for sec in ("structure.box", "structure.material"):
                if present[sec]:
                    key = next(k for k in given if k.startswith(sec + "."))
                    c.fail(key, f"given, but structure.kind = {kind!r} (a box takes them)")
            sections = _build_sections(c, given, base_dir)
            if dofs == "all" and sections is not None and sections.cg_offset is not None:
                # the axial motion of an offset mass centre: [mass, first_x; first_x, rot_xx]
                # must be positive definite, rot_xx = edge_inertia
                ei = sections.edge_inertia
                for i, (e, m) in enumerate(zip(sections.cg_offset, sections.mass)):
                    if m * e * e > 0 and (ei is None or not m * e * e < ei[i]):
                        have = "not given" if ei is None else f"{ei[i]:g}"
                        c.fail("structure.sections.edge_inertia",
                               f"entry {i}: must be > mass * cg_offset^2 = {m * e * e:g} with structure.dofs = "
                               f"'all' (rotary inertia of the offset mass about the reference axis), got {have}")

    aero_vals = _section_values(c, "aero")
    if kind == "typical_section" and "aero.lift_slope" not in given:
        aero_vals["lift_slope"] = "2d"     # an airfoil: no finite-span correction
    aero = Aero(**aero_vals)

    op = _section_values(c, "operating")
    sos = aero.speed_of_sound
    has_speed, has_mach = "operating.speed" in given, "operating.mach" in given
    if has_mach and (not has_speed or op["mach"] > 0):
        # mach governs (given alone, even 0; or given > 0 together with speed)
        if has_speed and not math.isclose(op["speed"], op["mach"] * sos, rel_tol=1e-6, abs_tol=1e-9):
            c.fail("operating.mach", f"give either operating.speed or operating.mach: speed = {op['speed']:g} m/s "
                   f"but mach * speed_of_sound = {op['mach'] * sos:g} m/s")
        op["speed"] = op["mach"] * sos
    else:
        op["mach"] = op["speed"] / sos
        if aero.model == "indicial" and op["mach"] >= 1.0:
            c.fail("operating.speed", f"is Mach {op['mach']:.3g} with speed_of_sound = {sos:g}; "
                   "the indicial model is subsonic (Mach < 1)")
    operating = Operating(**op)

    solver = Solver(**_section_values(c, "solver"))
    from twbgen_generated.structure_assembly import FIELD_COUNTS
    n_fields = FIELD_COUNTS[("all" if dofs == "all" else "ft") + ("_shear" if shear else "_rigid")]
    if kind == "typical_section":
        if "solver.modes" in given and solver.modes != 2:
            c.fail("solver.modes", f"a typical section has 2 degrees of freedom (both kept), got {solver.modes}")
        if aero.model != "none" and aero.semi_chord is None:
            c.fail("aero.semi_chord", "required with structure.kind = 'typical_section'")
        if op["omega"] != 0.0 or op["inflow"] != 0.0:
            c.fail("operating.omega" if op["omega"] else "operating.inflow",
                   "a typical section does not rotate (give operating.speed or operating.mach)")
    elif solver.modes > solver.trial_functions * n_fields:
        c.fail("solver.modes", f"must be <= trial_functions x fields = {solver.trial_functions} x {n_fields} "
               f"= {solver.trial_functions * n_fields}, got {solver.modes}")

    if aero.model != "none" and kind != "box" and aero.semi_chord is None \
            and sections.semi_chord is None:
        c.fail("aero.semi_chord", f"required with aero.model = {aero.model!r} and structure.kind = 'sections' "
               "(or give structure.sections.semi_chord)")

    windio_spec = None
    if kind == "windio":
        st_w = c.value("structure.windio.stations")
        windio_spec = WindIO(file=Path(c.value("structure.windio.file")),
                             stations=None if st_w is None else _frozen_array(st_w),
                             geometry=c.value("structure.windio.geometry"))
    if aero.switch_radius > 0.0 and not aero.switch_radius < length:
        c.fail("aero.switch_radius", f"must be < structure.length = {length:g} m (distance from the "
               f"blade root), got {aero.switch_radius:g}")
    if structure is None:
        structure = Structure(kind=kind, length=length, dofs=dofs, shear_deformable=shear,
                              box=box, material=material, sections=sections, windio=windio_spec,
                              typical_section=typical)
    case = Case(title=title, path=path, structure=structure, aero=aero, operating=operating,
                solver=solver, _given=original_given, _source=source,
                _overridden=frozenset(overridden))
    from twbgen.aero.validity import check_indicial_mach
    check_indicial_mach(case)
    return case


def _check_box_geometry(c: _Checker, box: Box, length: float):
    """A box that exists: walls thinner than the contour they sit on (at the
    root and at the tip: the dimensions are linear in z) and a slender beam
    (every dimension below the length; thin-walled beam theory)."""
    dims = {"width": (box.width, box.width * box.width_taper, "structure.box.width_taper"),
            "height": (box.height, box.height * box.height_taper, "structure.box.height_taper")}
    for name, (root, tip, taper_key) in dims.items():
        if not tip < length:
            c.fail(taper_key, f"the tip {name} {root:g} m x {tip / root:g} = {tip:g} m must be smaller than "
                   f"structure.length = {length:g} m (a slender beam)")
        if not root < length:
            c.fail(f"structure.box.{name}", f"must be smaller than structure.length = {length:g} m "
                   f"(a slender beam), got {root:g}")
    smallest, where = min((v, f"{name} at the {end}") for name, (r, t, _) in dims.items()
                          for v, end in ((r, "root"), (t, "tip")))
    if not box.wall_thickness < smallest:
        c.fail("structure.box.wall_thickness", f"must be smaller than the box ({where} {smallest:g} m; walls of "
               f"thickness {box.wall_thickness:g} m would overlap), got {box.wall_thickness:g}")


def _windio_given(c: _Checker, given: Mapping, base_dir: Path | None):
    """``kind = "windio"``: the sections computed from the windIO layup become
    the ``[structure.sections]`` tables (full 6x6, twist, chord, pitch axis)."""
    for key in given:
        if key.startswith("structure.sections."):
            c.fail(key, "given, but structure.kind = 'windio' (the sections come from structure.windio.file)")
    if "structure.length" in given:
        c.fail("structure.length", "comes from the windIO file (reference_axis.z) with structure.kind = 'windio'")
    file_value = c.value("structure.windio.file")
    if file_value is None:
        c.fail("structure.windio.file", "required with structure.kind = 'windio'")
    path = Path(file_value)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    if not path.is_file():
        c.fail("structure.windio.file", f"no such file: {path}")
    stations = c.value("structure.windio.stations")
    if stations is not None:
        if len(stations) < 2 or stations[0] != 0.0 or stations[-1] != 1.0 or \
                any(b <= a for a, b in zip(stations, stations[1:])):
            c.fail("structure.windio.stations", "must increase strictly from 0 to 1")
    from twbgen import windio
    tables, length, notes = windio.case_tables(path, stations, c.value("structure.windio.geometry"))
    merged = dict(given)
    merged.update({f"structure.sections.{k}": v for k, v in tables.items()})
    return merged, length, notes


def _check_region_bounds(c: _Checker, key: str, bounds) -> int:
    """Region boundaries as fractions of the length: at least 0 and 1,
    strictly increasing; returns how many bounds there are."""
    n = len(bounds)
    if n < 2:
        c.fail(key, f"needs at least 2 entries (0 and 1), got {n}")
    for i in range(1, n):
        if not bounds[i] > bounds[i - 1]:
            c.fail(key, f"must be strictly increasing, got {bounds[i - 1]:g} then {bounds[i]:g} (entries {i - 1}, {i})")
    if bounds[0] != 0.0 or bounds[-1] != 1.0:
        c.fail(key, f"must start at 0 and end at 1 (fractions of length), got {bounds[0]:g} .. {bounds[-1]:g}")
    return n


def _build_regions(c: _Checker):
    """``[structure.box.regions]``: bounds from 0 to 1, one value per region."""
    bounds = c.value("structure.box.regions.bounds")
    plies = c.value("structure.box.regions.ply_angle_deg")
    walls = c.value("structure.box.regions.wall_thickness")
    if bounds is None:
        for key, v in (("structure.box.regions.ply_angle_deg", plies),
                       ("structure.box.regions.wall_thickness", walls)):
            if v is not None:
                c.fail(key, "needs structure.box.regions.bounds (the region boundaries)")
        return None
    n = _check_region_bounds(c, "structure.box.regions.bounds", bounds)
    for key, v in (("structure.box.regions.ply_angle_deg", plies),
                   ("structure.box.regions.wall_thickness", walls)):
        if v is not None and len(v) != n - 1:
            c.fail(key, f"has {len(v)} entries but bounds defines {n - 1} regions")
    return Regions(_frozen_array(bounds), None if plies is None else _frozen_array(plies),
                   None if walls is None else _frozen_array(walls))


def _check_material(c: _Checker, m: Material):
    """Positive-definite orthotropic compliance (Jones, Mechanics of Composite
    Materials, eq. 2.47-2.49)."""
    pairs = (("nu12", m.nu12, m.E1, m.E2, "E1/E2"), ("nu13", m.nu13, m.E1, m.E3, "E1/E3"),
             ("nu23", m.nu23, m.E2, m.E3, "E2/E3"))
    for name, nu, Ei, Ej, ratio in pairs:
        if not nu * nu < Ei / Ej:
            c.fail(f"structure.material.{name}", f"{name}^2 must be < {ratio} = {Ei / Ej:.4g} for a positive "
                   f"definite lamina stiffness, got {name} = {nu:g}")
    det = 1.0 - m.nu12 * m.nu21 - m.nu23 * m.nu32 - m.nu13 * m.nu31 - 2.0 * m.nu21 * m.nu32 * m.nu13
    if not det > 0:
        c.fail("structure.material.nu23", "the Poisson ratios make the lamina stiffness indefinite: "
               f"1 - nu12 nu21 - nu23 nu32 - nu13 nu31 - 2 nu21 nu32 nu13 = {det:.4g} <= 0")


def _build_sections(c: _Checker, given: Mapping, base_dir: Path | None) -> Sections:
    file_value = c.value("structure.sections.file")
    file_path = None
    tables: dict[str, Any] = {}
    if file_value is not None:
        file_path = Path(file_value)
        if not file_path.is_absolute() and base_dir is not None:
            file_path = base_dir / file_path
        # Hook: the blade-file reader lives in twbgen.blade_files (another issue).
        if importlib.util.find_spec("twbgen.blade_files") is None:
            c.fail("structure.sections.file", "blade property files are not supported yet in this version "
                   "(give the tables in [structure.sections])")
        from twbgen import blade_files
        if not file_path.is_file():
            c.fail("structure.sections.file", f"no such file: {file_path}")
        read_tables = blade_files.read(file_path)
        for name, values in read_tables.items():
            key = f"structure.sections.{name}"
            if key in given:
                c.fail(key, f"given both in the case file and in {file_path.name}")
            tables[name] = values
    merged = dict(given)
    for name, values in tables.items():
        merged[f"structure.sections.{name}"] = np.asarray(values, dtype=float).tolist()
    _scalars_from_6x6(c, merged)
    c2 = _Checker(merged, c.source, c.overridden)

    values: dict[str, Any] = {}
    for name in _SECTION_TABLES:
        key = f"structure.sections.{name}"
        v = c2.value(key)
        if v is not None and len(v) == 0:
            if SCHEMA[key].required:
                c2.fail(key, "required table is empty")
            v = None
        values[name] = v

    st = values["stations"]
    n = len(st)
    if n < 2:
        c2.fail("structure.sections.stations", f"needs at least 2 stations (0 and 1), got {n}")
    for i in range(1, n):
        if not st[i] > st[i - 1]:
            c2.fail("structure.sections.stations",
                    f"must be strictly increasing, got {st[i - 1]:g} then {st[i]:g} (entries {i - 1}, {i})")
    if st[0] != 0.0 or st[-1] != 1.0:
        c2.fail("structure.sections.stations",
                f"must start at 0 and end at 1 (fractions of length), got {st[0]:g} .. {st[-1]:g}")
    for name in _SECTION_TABLES[1:]:
        v = values[name]
        if v is not None and len(v) != n:
            c2.fail(f"structure.sections.{name}", f"has {len(v)} entries but stations has {n}")
    a56 = values["flap_twist_coupling"]
    if a56 is not None:
        for i, (k, ei, gj) in enumerate(zip(a56, values["EI_flap"], values["GJ"])):
            if not k * k < ei * gj:
                c2.fail("structure.sections.flap_twist_coupling",
                        f"entry {i}: a56^2 must be < EI_flap GJ (positive definite stiffness), got {k:g}")
    for i, ip in enumerate(values["torsional_inertia"]):
        if not ip > 0:   # a twist without inertia: a singular mass matrix, found by LAPACK otherwise
            c2.fail("structure.sections.torsional_inertia",
                    f"entry {i}: must be > 0 (every model carries the twist phi, which needs inertia), got {ip:g}")
    cg = values["cg_offset"]
    if cg is not None:
        for i, (e, m, ip) in enumerate(zip(cg, values["mass"], values["torsional_inertia"])):
            if not m * e * e < ip:
                c2.fail("structure.sections.cg_offset",
                        f"entry {i}: mass * cg_offset^2 = {m * e * e:g} must be < torsional_inertia {ip:g} "
                        "(the polar inertia about the reference axis includes the offset mass)")
    _check_6x6(c2, values)
    regions = _build_section_regions(c2, values)
    arrays = {k: (None if v is None else _frozen_array(v)) for k, v in values.items()}
    return Sections(**arrays, file=file_path, regions=regions)


def _build_section_regions(c: _Checker, values: dict):
    """``[structure.sections.regions]``: bounds from 0 to 1, one coupling
    coefficient per region (the rule |c| < 1 is the key's)."""
    bounds = c.value("structure.sections.regions.bounds")
    coef = c.value("structure.sections.regions.flap_twist_coefficient")
    key = "structure.sections.regions.flap_twist_coefficient"
    if bounds is None and coef is None:
        return None
    if coef is None:
        c.fail("structure.sections.regions.bounds", f"given without {key}")
    if bounds is None:
        c.fail(key, "needs structure.sections.regions.bounds (the region boundaries)")
    n = _check_region_bounds(c, "structure.sections.regions.bounds", bounds)
    if len(coef) != n - 1:
        c.fail(key, f"has {len(coef)} entries but bounds defines {n - 1} regions")
    for other in ("flap_twist_coupling", "stiffness_6x6"):
        if values.get(other) is not None:
            c.fail(key, f"cannot be combined with structure.sections.{other} (give the coupling one way)")
    return SectionRegions(_frozen_array(bounds), _frozen_array(coef))


# Scalar tables read off full 6x6 tables when not given (BeamDyn ordering:
# K33 EA, K44 edge and K55 flap bending, K66 torsion; M11 mass, M44/M55 rotary
# inertias, M66 polar inertia).  They are what `twbgen sections` reports; the
# structure uses the full matrices.
_FROM_6X6 = {"mass": ("mass_6x6", 0, 0), "torsional_inertia": ("mass_6x6", 5, 5),
             "EI_flap": ("stiffness_6x6", 4, 4), "GJ": ("stiffness_6x6", 5, 5)}


def _scalars_from_6x6(c: _Checker, merged: dict):
    from twbgen.timoshenko_tables import upper_to_full
    has = [f"structure.sections.{t}" in merged for t in ("stiffness_6x6", "mass_6x6")]
    if has[0] != has[1]:
        c.fail(f"structure.sections.{'mass_6x6' if has[0] else 'stiffness_6x6'}",
               "give stiffness_6x6 and mass_6x6 together")
    for name, (table, i, j) in _FROM_6X6.items():
        key, src = f"structure.sections.{name}", f"structure.sections.{table}"
        if key in merged or not isinstance(merged.get(src), list):
            continue
        try:
            merged[key] = [float(upper_to_full(row)[i, j]) for row in merged[src]]
        except (ValueError, TypeError):
            return   # malformed: the matrices' own check names it


def _check_6x6(c: _Checker, values: dict):
    """Full 6x6 section tables: both or none, positive-definite stiffness and
    mass (Cholesky), and the mass matrix of a rigid section (the thesis's
    inertia integrals reproduce its kinetic energy; derive/timoshenko.py)."""
    K, M = values["stiffness_6x6"], values["mass_6x6"]
    if (K is None) != (M is None):
        missing = "mass_6x6" if M is None else "stiffness_6x6"
        c.fail(f"structure.sections.{missing}", "give stiffness_6x6 and mass_6x6 together")
    if K is None:
        return
    from twbgen.timoshenko_tables import mass_misfit, upper_to_full
    for name, tab in (("stiffness_6x6", K), ("mass_6x6", M)):
        for i, row in enumerate(tab):
            full = upper_to_full(row)
            scale = np.sqrt(np.outer(np.abs(np.diag(full)), np.abs(np.diag(full)))) + 1e-300
            try:
                np.linalg.cholesky(full / scale)
            except np.linalg.LinAlgError:
                c.fail(f"structure.sections.{name}", f"entry {i} (station {values['stations'][i]:g}): the 6x6 "
                       "matrix is not positive definite")
    for i, row in enumerate(M):
        label, misfit = mass_misfit(upper_to_full(row))
        if misfit > 1e-6:
            c.fail("structure.sections.mass_6x6", f"entry {i} (station {values['stations'][i]:g}): not the mass "
                   f"matrix of a rigid section (kinetic-energy term {label} misfit {misfit:.3g} relative)")


# ---------------------------------------------------------------------------
# Packaged examples
# ---------------------------------------------------------------------------

def _examples_dir() -> Path:
    return Path(__file__).resolve().parent / "examples"


def example_names() -> list[str]:
    """Names of the built-in example cases (``src/twbgen/examples/*.toml``)."""
    d = _examples_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def example_path(name: str) -> Path:
    """Path of the built-in example ``name`` (with or without ``.toml``)."""
    stem = name[:-5] if name.endswith(".toml") else name
    p = _examples_dir() / f"{stem}.toml"
    if "/" in stem or "\\" in stem or not p.is_file():
        names = ", ".join(example_names()) or "none"
        raise CaseError(f"{name}: no such built-in example (available: {names})")
    return p


def load_example(name: str, overrides: Mapping[str, Any] | None = None) -> Case:
    """:func:`load_case` on a built-in example."""
    return load_case(example_path(name), overrides)
