"""Case loader: defaults, validation messages, overrides (docs/interface.md)."""
import math
import textwrap

import numpy as np
import pytest

from twbgen.case import (SCHEMA, case_from_dict, example_names, example_path, is_known_key,
                         load_case, load_example, parse_override, parse_value)
from twbgen.errors import CaseError

BOX = """\
title = "test box"
[structure]
kind = "box"
length = 2.0
[structure.box]
layup = "CAS"
ply_angle_deg = 45.0
width = 0.254
height = 0.0681
wall_thickness = 0.0102
[structure.material]
E1 = 206.8e9
[aero]
model = "wagner"
[operating]
speed = 50.0
[solver]
trial_functions = 7
"""

SECTIONS = """\
[structure]
kind = "sections"
length = 10.0
[structure.sections]
stations = [0.0, 0.5, 1.0]
mass = [12.0, 10.0, 9.0]
torsional_inertia = [0.5, 0.4, 0.3]
EI_flap = [2.0e6, 1.5e6, 1.2e6]
GJ = [4.0e5, 3.0e5, 2.5e5]
[aero]
model = "none"
"""


def write(tmp_path, text, name="case.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def edit(text, section, line):
    """Insert/replace ``line`` (key = value) in [section] of ``text``."""
    key = line.split("=")[0].strip()
    out, current, done = [], None, False
    lines = text.splitlines()
    for ln in lines:
        s = ln.strip()
        if s.startswith("["):
            if current == section and not done:
                out.append(line)
                done = True
            current = s.strip("[]")
            out.append(ln)
            continue
        if current == section and s.split("=")[0].strip() == key:
            if not done:
                out.append(line)
                done = True
            continue
        out.append(ln)
    if not done:
        if current != section:
            out.append(f"[{section}]")
        out.append(line)
    return "\n".join(out) + "\n"


def drop(text, key_line_start):
    return "\n".join(ln for ln in text.splitlines() if not ln.startswith(key_line_start)) + "\n"


def rejected(tmp_path, text, key, *fragments):
    p = write(tmp_path, text)
    with pytest.raises(CaseError) as info:
        load_case(p)
    msg = str(info.value)
    assert "case.toml" in msg, msg
    assert f"{key}:" in msg, msg
    for f in fragments:
        assert f in msg, msg
    assert "\n" not in msg
    return msg


# ---------------------------------------------------------------------------
# Examples and defaults
# ---------------------------------------------------------------------------

def test_examples_load():
    assert {"table_2_5_cas", "table_4_3_cas_m75", "table_4_5_aluminium"} <= set(example_names())
    for name in example_names():
        case = load_example(name)
        assert case.title
        assert case.structure.kind in ("box", "sections", "windio", "typical_section")
        # each example says where its data come from in its first comment lines
        head = " ".join(example_path(name).read_text().splitlines()[:3])
        assert head.startswith("#")


def test_example_values():
    c = load_example("table_2_5_cas")
    assert (c.structure.length, c.structure.box.width, c.structure.box.height,
            c.structure.box.wall_thickness) == (2.03, 0.254, 0.0681, 0.0102)
    assert c.structure.box.layup == "CAS" and c.structure.box.ply_angle_deg == 45.0
    m = c.structure.material
    assert (m.E1, m.E2, m.E3, m.G12, m.G13, m.G23, m.density) == \
        (206.8e9, 5.17e9, 5.17e9, 2.55e9, 2.55e9, 1.38e9, 1528.0)
    assert c.aero.model == "none"

    w = load_example("table_4_3_cas_m75")
    assert w.structure.box.ply_angle_deg == -75.0 and w.structure.length == 14.0
    assert (w.aero.model, w.aero.density, w.aero.a, w.aero.lift_slope) == ("wagner", 1.225, 0.3, "2d")
    assert w.aero.semi_chord is None and w.semi_chord_at(0.0) == 0.757   # the box width
    assert w.structure.material.G12 == 3.1e9 and w.structure.material.G23 == 2.55e9

    al = load_example("table_4_5_aluminium")
    assert (al.structure.box.width, al.structure.box.height, al.structure.length) == (0.49, 0.19, 5.0)
    assert al.structure.material.G12 == pytest.approx(70e9 / 2.6)
    assert al.structure.material.density == 2700.0


def test_defaults_minimal_box(tmp_path):
    p = write(tmp_path, '[structure]\nkind = "box"\nlength = 14.0\n', "minimal.toml")
    c = load_case(p)
    assert c.title == "minimal"
    assert c.path == p.resolve()
    s = c.structure
    assert (s.dofs, s.shear_deformable, s.sections) == ("all", True, None)
    b = s.box
    assert (b.layup, b.ply_angle_deg, b.width, b.height, b.wall_thickness) == ("CAS", -75.0, 0.757, 0.1, 0.03)
    assert (b.width_taper, b.height_taper, b.pretwist_tip_deg) == (1.0, 1.0, 0.0)
    m = s.material
    assert (m.E1, m.E2, m.E3, m.G12, m.G13, m.G23) == (206.8e9, 5.17e9, 5.17e9, 3.1e9, 3.1e9, 2.55e9)
    assert (m.nu12, m.nu13, m.nu23, m.density) == (0.25, 0.25, 0.25, 1528.0)
    a = c.aero
    assert (a.model, a.density, a.speed_of_sound, a.a, a.lift_slope, a.sweep_deg, a.mach_switch) == \
        ("wagner", 1.225, 340.3, 0.3, "finite-span", 0.0, 0.3)
    assert a.semi_chord is None and a.aspect_ratio is None
    o = c.operating
    assert (o.speed, o.omega, o.hub_radius, o.inflow) == (100.0, 0.0, 0.0, 0.0)
    assert o.mach == pytest.approx(100.0 / 340.3)
    assert (c.solver.trial_functions, c.solver.modes, c.solver.basis) == (7, 7, "legendre")
    # semi-chord default: the box width, following the taper; AR = 2 L / (2 b_mean)
    assert c.semi_chord_at(0.5) == 0.757
    assert c.mean_semi_chord() == 0.757
    assert c.aspect_ratio() == pytest.approx(14.0 / 0.757)
    t = c.with_overrides({"structure.box.width_taper": 0.5})
    assert t.semi_chord_at(1.0) == pytest.approx(0.757 * 0.5)
    assert t.mean_semi_chord() == pytest.approx(0.757 * 0.75)
    assert t.structure.box.width_at(np.array([0.0, 1.0])).tolist() == pytest.approx([0.757, 0.3785])
    assert c.with_overrides({"aero.semi_chord": 0.5}).semi_chord_at(1.0) == 0.5


def test_sections_case(tmp_path):
    c = load_case(write(tmp_path, SECTIONS))
    s = c.structure.sections
    assert c.structure.box is None and c.structure.material is None
    assert isinstance(s.stations, np.ndarray) and s.stations.dtype == float
    assert s.mass.tolist() == [12.0, 10.0, 9.0]
    assert s.EA is None and s.flap_inertia is None and s.semi_chord is None and s.file is None
    assert s.interp("mass", 0.25) == pytest.approx(11.0)
    with pytest.raises(ValueError):
        s.mass[0] = 1.0  # read-only
    # empty optional table -> None; ints accepted as floats
    c2 = load_case(write(tmp_path, edit(SECTIONS, "structure.sections", "GA_flap = []")))
    assert c2.structure.sections.GA_flap is None
    c3 = load_case(write(tmp_path, edit(SECTIONS, "structure.sections", "EA = [1, 2, 3]")))
    assert c3.structure.sections.EA.tolist() == [1.0, 2.0, 3.0]


def test_schema_and_known_keys():
    assert is_known_key("structure.box.ply_angle_deg")
    assert is_known_key("operating.speed")
    assert not is_known_key("structure.box")
    assert not is_known_key("structure.box.ply_angle")
    assert SCHEMA["structure.box.wall_thickness"].unit == "m"
    assert SCHEMA["structure.kind"].required
    assert SCHEMA["solver.trial_functions"].default == 7


def test_to_dict_round_trip():
    c = load_example("table_4_3_cas_m75")
    d = c.to_dict()
    assert d["structure"]["box"]["ply_angle_deg"] == -75.0
    assert d["aero"]["aspect_ratio"] is None
    assert "sections" not in d["structure"]
    assert case_from_dict(d).to_dict() == d


# ---------------------------------------------------------------------------
# Rejections: each names the file and the key
# ---------------------------------------------------------------------------

def test_unknown_keys(tmp_path):
    msg = rejected(tmp_path, edit(BOX, "structure.box", "widht = 0.3"), "structure.box.widht", "width")
    assert "did you mean" in msg
    rejected(tmp_path, BOX + "\n[structur]\nkind = 'box'\n", "structur", "unknown key", "structure")
    rejected(tmp_path, "colour = 1\n" + BOX, "colour", "unknown key")
    rejected(tmp_path, edit(BOX, "aero", "lift_slop = 6.0"), "aero.lift_slop", "lift_slope")
    rejected(tmp_path, BOX + "\n[structure.box.extra]\nx = 1\n", "structure.box.extra", "unknown key")
    rejected(tmp_path, '[structure]\nkind = "box"\nlength = 1.0\nbox = 3\n', "structure.box", "table")


@pytest.mark.parametrize("key", ["structure.kind", "structure.length"])
def test_missing_required(tmp_path, key):
    rejected(tmp_path, drop(BOX, key.split(".")[1]), key, "required")


@pytest.mark.parametrize("table", ["stations", "mass", "torsional_inertia", "EI_flap", "GJ"])
def test_missing_required_section_tables(tmp_path, table):
    rejected(tmp_path, drop(SECTIONS, table + " ="), f"structure.sections.{table}", "required")


@pytest.mark.parametrize("section,line,key,frag", [
    ("structure.box", 'ply_angle_deg = "45"', "structure.box.ply_angle_deg", "string '45'"),
    ("structure", "length = true", "structure.length", "boolean"),
    ("structure", 'length = "2"', "structure.length", "expected a number"),
    ("structure", "shear_deformable = 1", "structure.shear_deformable", "true or false"),
    ("structure.box", "layup = 1", "structure.box.layup", "expected a string"),
    ("solver", "trial_functions = 7.5", "solver.trial_functions", "integer"),
    ("solver", "modes = true", "solver.modes", "integer"),
    ("aero", "lift_slope = true", "aero.lift_slope", "positive number"),
    ("aero", "density = [1.2]", "aero.density", "expected a number"),
    ("structure.material", "E1 = nan", "structure.material.E1", "finite"),
    ("operating", "speed = inf", "operating.speed", "finite"),
])
def test_wrong_types(tmp_path, section, line, key, frag):
    rejected(tmp_path, edit(BOX, section, line), key, frag)


@pytest.mark.parametrize("section,line,key", [
    ("structure", 'kind = "tube"', "structure.kind"),
    ("structure", 'dofs = "flap"', "structure.dofs"),
    ("structure.box", 'layup = "cas"', "structure.box.layup"),
    ("aero", 'model = "theodorsen"', "aero.model"),
    ("aero", 'lift_slope = "3d"', "aero.lift_slope"),
    ("solver", 'basis = "chebyshev"', "solver.basis"),
])
def test_enumerations(tmp_path, section, line, key):
    rejected(tmp_path, edit(BOX, section, line), key, "must be one of")


@pytest.mark.parametrize("section,line,key", [
    ("structure", "length = 0", "structure.length"),
    ("structure", "length = -2.0", "structure.length"),
    ("structure.box", "width = -0.1", "structure.box.width"),
    ("structure.box", "height = 0.0", "structure.box.height"),
    ("structure.box", "wall_thickness = -0.01", "structure.box.wall_thickness"),
    ("structure.box", "width_taper = 0.0", "structure.box.width_taper"),
    ("structure.box", "height_taper = -0.5", "structure.box.height_taper"),
    ("structure.material", "E1 = 0.0", "structure.material.E1"),
    ("structure.material", "E2 = -5e9", "structure.material.E2"),
    ("structure.material", "G23 = 0", "structure.material.G23"),
    ("structure.material", "density = 0", "structure.material.density"),
    ("aero", "density = 0.0", "aero.density"),
    ("aero", "speed_of_sound = 0", "aero.speed_of_sound"),
    ("aero", "lift_slope = -6.28", "aero.lift_slope"),
    ("aero", "semi_chord = 0", "aero.semi_chord"),
    ("aero", "aspect_ratio = -1", "aero.aspect_ratio"),
    ("aero", "mach_switch = 1.0", "aero.mach_switch"),
    ("aero", "mach_switch = 0", "aero.mach_switch"),
    ("aero", "sweep_deg = 90", "aero.sweep_deg"),
    ("operating", "mach = 1.0", "operating.mach"),
    ("operating", "mach = -0.1", "operating.mach"),
    ("operating", "omega = -1.0", "operating.omega"),
    ("operating", "speed = -1.0", "operating.speed"),
    ("operating", "hub_radius = -1.0", "operating.hub_radius"),
    ("solver", "trial_functions = 0", "solver.trial_functions"),
    ("solver", "trial_functions = 31", "solver.trial_functions"),
    ("solver", "modes = 0", "solver.modes"),
    ("solver", "modes = 50", "solver.modes"),
])
def test_non_physical(tmp_path, section, line, key):
    rejected(tmp_path, edit(BOX, section, line), key, "must be")


def test_negative_thickness_message(tmp_path):
    msg = rejected(tmp_path, edit(BOX, "structure.box", "wall_thickness = -0.01"),
                   "structure.box.wall_thickness")
    assert msg.endswith("case.toml: structure.box.wall_thickness: must be > 0, got -0.01")


def test_poisson_ratios(tmp_path):
    # pairwise bound nu_ij^2 < E_i / E_j
    rejected(tmp_path, edit(BOX, "structure.material", "nu23 = 1.2"), "structure.material.nu23", "positive")
    rejected(tmp_path, edit(BOX, "structure.material", "nu12 = 7.0"), "structure.material.nu12", "E1/E2")
    # determinant: isotropic nu = 0.6 passes the pairwise bound but is indefinite
    iso = BOX
    for ln in ["E1 = 70e9", "E2 = 70e9", "E3 = 70e9", "nu12 = 0.6", "nu13 = 0.6", "nu23 = 0.6"]:
        iso = edit(iso, "structure.material", ln)
    rejected(tmp_path, iso, "structure.material.nu23", "indefinite")
    ok = iso.replace("0.6", "0.3")
    assert load_case(write(tmp_path, ok)).structure.material.nu21 == pytest.approx(0.3)


@pytest.mark.parametrize("line,key,frag", [
    ("stations = [0.0, 0.5, 0.5]", "stations", "increasing"),
    ("stations = [0.0, 0.7, 0.5]", "stations", "increasing"),
    ("stations = [0.1, 0.5, 1.0]", "stations", "start at 0"),
    ("stations = [0.0, 0.5, 0.9]", "stations", "end at 1"),
    ("mass = [12.0, 10.0]", "mass", "entries but stations has 3"),
    ("cg_offset = [0.0, 0.1]", "cg_offset", "entries"),
    ("mass = [12.0, 0.0, 9.0]", "mass", "must be > 0"),
    ("EI_flap = [2e6, -1e6, 1e6]", "EI_flap", "must be > 0"),
    ("GJ = [0, 1, 1]", "GJ", "must be > 0"),
    ("EA = [1, 0, 1]", "EA", "must be > 0"),
    ("GA_flap = [1, 1, 0]", "GA_flap", "must be > 0"),
    ("torsional_inertia = [0.5, -0.1, 0.3]", "torsional_inertia", ">= 0"),
    ("flap_inertia = [0.0, -0.1, 0.0]", "flap_inertia", ">= 0"),
    ("flap_twist_coupling = [1e6, 0, 0]", "flap_twist_coupling", "EI_flap GJ"),
    ('mass = [12.0, "10", 9.0]', "mass", "expected a number"),
    ("mass = 12.0", "mass", "list of numbers"),
    ("stations = []", "stations", "empty"),
    ("semi_chord = [0.5, 0.5]", "semi_chord", "entries"),
])
def test_section_tables(tmp_path, line, key, frag):
    rejected(tmp_path, edit(SECTIONS, "structure.sections", line), f"structure.sections.{key}", frag)


def test_kind_and_tables_must_agree(tmp_path):
    rejected(tmp_path, BOX + "[structure.sections]\nmass = [1.0, 1.0]\n", "structure.sections.mass", "kind")
    rejected(tmp_path, SECTIONS + "[structure.box]\nwidth = 0.3\n", "structure.box.width", "kind")


def test_sections_semi_chord_needed_with_aero(tmp_path):
    text = SECTIONS.replace('model = "none"', 'model = "wagner"')
    rejected(tmp_path, text, "aero.semi_chord", "required")
    c = load_case(write(tmp_path, edit(text, "structure.sections", "semi_chord = [1.0, 0.8, 0.6]")))
    assert c.semi_chord_at(1.0) == pytest.approx(0.6)
    assert c.mean_semi_chord() == pytest.approx(0.8)


def test_bad_blade_file_is_named(tmp_path):
    """A blade property file that cannot be read names the file and the line
    (the readers themselves are tested in tests/test_blade_*.py)."""
    (tmp_path / "blade.dat").write_text("x\n")
    p = write(tmp_path, edit(SECTIONS, "structure.sections", 'file = "blade.dat"'))
    with pytest.raises(CaseError) as info:
        load_case(p)
    msg = str(info.value)
    assert "blade.dat" in msg and "line" in msg and "\n" not in msg


def test_speed_and_mach(tmp_path):
    c = load_case(write(tmp_path, edit(drop(BOX, "speed"), "operating", "mach = 0.5")))
    assert c.operating.mach == 0.5 and c.operating.speed == pytest.approx(170.15)
    # a mach given alone governs, even 0
    c0 = load_case(write(tmp_path, edit(drop(BOX, "speed"), "operating", "mach = 0.0")))
    assert c0.operating.speed == 0.0
    # interface.md's example gives speed = 100 and mach = 0: speed governs
    c1 = load_case(write(tmp_path, edit(BOX, "operating", "mach = 0.0")))
    assert c1.operating.speed == 50.0 and c1.operating.mach == pytest.approx(50 / 340.3)
    rejected(tmp_path, edit(BOX, "operating", "mach = 0.5"), "operating.mach", "either")
    # overriding one replaces the other
    v = c.with_overrides({"operating.speed": 80.0})
    assert v.operating.speed == 80.0 and v.operating.mach == pytest.approx(80 / 340.3)
    m = c1.with_overrides({"operating.mach": 0.3})
    assert m.operating.speed == pytest.approx(0.3 * 340.3)
    # indicial is subsonic
    rejected(tmp_path, edit(edit(BOX, "aero", 'model = "indicial"'), "operating", "speed = 400.0"),
             "operating.speed", "subsonic")


def test_not_toml_and_missing_file(tmp_path):
    p = write(tmp_path, "[structure\nkind = 'box'\n")
    with pytest.raises(CaseError, match="case.toml: not valid TOML"):
        load_case(p)
    with pytest.raises(CaseError, match="nothere.toml: no such case file"):
        load_case(tmp_path / "nothere.toml")


# ---------------------------------------------------------------------------
# Overrides
# ---------------------------------------------------------------------------

def test_overrides_at_load_and_revalidate(tmp_path):
    p = write(tmp_path, BOX)
    c = load_case(p, overrides={"structure.box.ply_angle_deg": -60, "aero.model": "indicial"})
    assert c.structure.box.ply_angle_deg == -60.0 and isinstance(c.structure.box.ply_angle_deg, float)
    assert c.aero.model == "indicial"
    with pytest.raises(CaseError, match=r"case.toml: structure.box.wall_thickness: must be > 0.*override"):
        load_case(p, overrides={"structure.box.wall_thickness": -0.01})
    with pytest.raises(CaseError, match=r"structure.box.ply_angl\b.*unknown key.*ply_angle_deg"):
        load_case(p, overrides={"structure.box.ply_angl": 1.0})
    with pytest.raises(CaseError, match="is a section"):
        load_case(p, overrides={"structure.box": {}})
    # overrides are applied before validation: a bad file value can be fixed
    bad = write(tmp_path, edit(BOX, "structure.box", "wall_thickness = -1.0"), "bad.toml")
    assert load_case(bad, {"structure.box.wall_thickness": 0.01}).structure.box.wall_thickness == 0.01


def test_with_overrides_is_a_new_case(tmp_path):
    c = load_case(write(tmp_path, BOX))
    d = c.with_overrides({"operating.speed": 120.0, "structure.box.ply_angle_deg": -30.0})
    assert (d.operating.speed, d.structure.box.ply_angle_deg) == (120.0, -30.0)
    assert (c.operating.speed, c.structure.box.ply_angle_deg) == (50.0, 45.0)
    assert d.path == c.path and d.title == c.title
    e = c.replace(**{"solver.trial_functions": 9})
    assert e.solver.trial_functions == 9
    assert c.get("structure.box.ply_angle_deg") == 45.0
    with pytest.raises(CaseError, match="operating.speed: must be >= 0"):
        c.with_overrides({"operating.speed": -5.0})
    with pytest.raises(CaseError, match="unknown key"):
        c.with_overrides({"operating.sped": 5.0})
    # None restores the default
    assert c.with_overrides({"operating.speed": None}).operating.speed == 100.0
    # numpy values are accepted
    assert c.with_overrides({"operating.speed": np.float64(3.0)}).operating.speed == 3.0


def test_parse_value_and_override():
    assert parse_value("-60") == -60
    assert parse_value("1.5e3") == 1500.0
    assert parse_value("true") is True
    assert parse_value('"indicial"') == "indicial"
    assert parse_value("indicial") == "indicial"
    assert parse_value("[0, 1]") == [0, 1]
    assert parse_override("aero.model=indicial") == ("aero.model", "indicial")
    assert parse_override("structure.box.ply_angle_deg=-60") == ("structure.box.ply_angle_deg", -60)
    with pytest.raises(CaseError, match="--set aero.modle: unknown key.*aero.model"):
        parse_override("aero.modle=wagner")
    with pytest.raises(CaseError, match="KEY=VALUE"):
        parse_override("aero.model")


def test_ints_as_floats_not_bools(tmp_path):
    c = load_case(write(tmp_path, edit(BOX, "structure", "length = 3")))
    assert c.structure.length == 3.0 and isinstance(c.structure.length, float)
    assert math.isclose(load_case(write(tmp_path, edit(BOX, "aero", "lift_slope = 6"))).aero.lift_slope, 6.0)


def test_cg_offset_beyond_polar_inertia_is_rejected(tmp_path):
    text = edit(SECTIONS, "structure.sections", "cg_offset = [0.5, 0.5, 0.5]")
    p = write(tmp_path, text)
    with pytest.raises(CaseError) as info:
        load_case(p)
    assert "structure.sections.cg_offset" in str(info.value)


def test_cg_offset_needs_edge_inertia_with_all_unknowns(tmp_path):
    """With the axial motion (dofs = "all") an offset mass centre makes the
    mass matrix indefinite unless the rotary inertia about y exceeds
    mass * cg_offset^2: rejected naming edge_inertia, accepted with it."""
    text = edit(SECTIONS, "structure.sections", "cg_offset = [0.1, 0.1, 0.1]")
    text = edit(text, "structure.sections", "EI_edge = [2.0e7, 1.5e7, 1.2e7]")
    with pytest.raises(CaseError) as info:
        load_case(write(tmp_path, text))
    assert "structure.sections.edge_inertia" in str(info.value) and "0.12" in str(info.value)
    ok = load_case(write(tmp_path, edit(text, "structure.sections", "edge_inertia = [0.3, 0.25, 0.2]")))
    from twbgen.modal import modes
    assert modes(ok).frequencies_hz[0] > 0
    flap_torsion = edit(text, "structure", 'dofs = "flap-torsion"')
    assert load_case(write(tmp_path, flap_torsion)).structure.sections.edge_inertia is None


def test_section_keys_index_equals_schema_scan():
    """The keys-by-section index built at import lists each section's keys
    as a scan of the schema does, in the same order."""
    from twbgen.case import SCHEMA, _section_keys
    for section in {key.section for key in SCHEMA.values()} | {"no.such.section"}:
        assert _section_keys(section) == tuple(k for k in SCHEMA if SCHEMA[k].section == section)
