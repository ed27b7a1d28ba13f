"""Free vibration against thesis tables, beam theory and a published table of
rotating-beam frequencies."""
import math

import numpy as np
import pytest

import twbgen
from twbgen.case import case_from_dict, example_path

# Thesis Tables 2-5..2-8 "present study" and NASTRAN columns (Hz), Table 2-4 box
# read as mid-line dimensions (0.254 x 0.0681 m, h = 0.0102 m): the outer
# reading (mid-line 0.2438 x 0.0579 m) lowers the first flap frequency ~15 %.
THESIS_2_5_TO_2_8 = {
    # (layup, pretwist): [(present, nastran, label), ...]
    ("CAS", 0.0): [(9.15, 9.24, "1F"), (27.7, 25.58, "1C"), (56.7, 56.17, "2F"), (151.0, 148.14, "1T")],
    ("CAS", 40.0): [(10.05, 9.37, "1F"), (27.2, 24.32, "1C"), (62.68, 59.77, "2F"), (148.0, 146.12, "1T")],
    ("CUS", 0.0): [(9.39, 9.22, "1F"), (27.63, 25.32, "1C"), (59.19, 56.74, "2F"), (125.56, 125.32, "1T")],
    ("CUS", 40.0): [(10.02, 9.24, "1F"), (26.12, 23.94, "1C"), (64.26, 61.82, "2F"), (122.01, 120.4, "1T")],
}
# Entries that miss 5 %, with the reason found (see docs/validation.md).
KNOWN_MISSES = {
    ("CUS", 40.0, "1F"): "first flap 9.40 Hz vs thesis 10.02 (-6.2 %) but NASTRAN 9.24 (+1.7 %): the thesis "
                         "raises 1F by 7-10 % with 40 deg pretwist where NASTRAN and this model raise it ~1 %",
}


@pytest.fixture(scope="module")
def table_2_4_box(examples):
    return twbgen.load_case(examples / "table_2_5_cas.toml")


def _entries():
    for (layup, beta), rows in THESIS_2_5_TO_2_8.items():
        for k, (present, nastran, label) in enumerate(rows):
            marks = []
            if (layup, beta, label) in KNOWN_MISSES:
                marks = [pytest.mark.xfail(reason=KNOWN_MISSES[(layup, beta, label)], strict=True)]
            yield pytest.param(layup, beta, k, present, nastran, label, marks=marks,
                               id=f"{layup}-beta{beta:g}-{label}")


@pytest.mark.parametrize("layup,beta,k,present,nastran,label", list(_entries()))
def test_thesis_tables_2_5_to_2_8(table_2_4_box, layup, beta, k, present, nastran, label):
    case = table_2_4_box.with_overrides({"structure.box.layup": layup, "structure.box.pretwist_tip_deg": beta,
                                         "solver.trial_functions": 9})
    result = twbgen.modes(case, count=8)
    match = [f for f, lab in zip(result.frequencies_hz, result.labels) if lab == label]
    assert match, f"no {label} mode in {result.labels}"
    assert match[0] == pytest.approx(present, rel=0.05)


def test_frequencies_symmetric_in_ply_angle(table_2_4_box):
    """Untwisted beams: +theta and -theta give the same spectrum (2.7.2.1.1)."""
    for layup in ("CAS", "CUS"):
        f = [twbgen.modes(table_2_4_box.with_overrides({"structure.box.layup": layup,
                                                         "structure.box.ply_angle_deg": sgn * 30.0}),
                          count=6).frequencies_hz for sgn in (1, -1)]
        assert np.allclose(f[0], f[1], rtol=1e-9)


def test_isotropic_box_against_cantilever_beam_theory(examples):
    """Table 4-5 aluminium box (mid-line 0.49 x 0.19 m): first flap and edge
    against Euler-Bernoulli cantilever, first torsion against St Venant
    (free warping) torsion, within 2 %."""
    case = twbgen.load_case(examples / "table_4_5_aluminium.toml")
    r = twbgen.modes(case, count=8)
    E, G, rho, L, l, d, h = 70e9, 70e9 / 2.6, 2700.0, 5.0, 0.49, 0.19, 0.01
    m = rho * 2 * h * (l + d)
    EI_f = E * (h * d**3 / 6 + l * h * d**2 / 2)
    EI_e = E * (h * l**3 / 6 + d * h * l**2 / 2)
    GJ = 4 * (l * d)**2 * G * h / (2 * (l + d))
    Ip = rho * h * ((d**3 + 3 * d**2 * l) + (l**3 + 3 * l**2 * d)) / 6
    beam = 1.8751040687**2 / (2 * math.pi * L**2)
    want = {"1F": beam * math.sqrt(EI_f / m), "1C": beam * math.sqrt(EI_e / m),
            "1T": math.sqrt(GJ / Ip) / (4 * L)}
    got = dict(zip(r.labels, r.frequencies_hz))
    for label, f in want.items():
        assert got[label] == pytest.approx(f, rel=0.02), label
    # thesis Table 4-6 linear column: 9.7 and 20.01 Hz (first flap, first edge)
    assert got["1F"] == pytest.approx(9.7, rel=0.03)
    assert got["1C"] == pytest.approx(20.01, rel=0.05)


# Wright, Smith, Thresher & Wang, "Vibration modes of centrifugally stiffened
# beams", J. Appl. Mech. 49 (1982) 197-202, Table 1 (also quoted by Hodges &
# Rutkowski, AIAA J. 19 (1981) 1459 and Banerjee, JSV 233 (2000) 857): uniform
# Euler-Bernoulli cantilever, no hub offset, frequencies omega sqrt(m L^4/EI)
# versus lambda = Omega sqrt(m L^4/EI).
WRIGHT_1982 = {0: (3.5160, 22.0345), 1: (3.6816, 22.1810), 2: (4.1373, 22.6149),
               3: (4.7973, 23.3203), 4: (5.5850, 24.2733), 5: (6.4495, 25.4461),
               6: (7.3604, 26.8091)}


def uniform_beam(omega, N=10, hub=0.0):
    return case_from_dict({
        "title": "uniform EB cantilever",
        "structure": {"kind": "sections", "length": 1.0, "dofs": "flap-torsion",
                      "sections": {"stations": [0.0, 1.0], "mass": [1.0, 1.0],
                                   "torsional_inertia": [1e-3, 1e-3], "EI_flap": [1.0, 1.0],
                                   "GJ": [1.0, 1.0]}},
        "aero": {"model": "none"},
        "operating": {"omega": omega, "hub_radius": hub},
        "solver": {"trial_functions": N, "modes": 4},
    })


@pytest.mark.parametrize("lam", sorted(WRIGHT_1982))
def test_rotating_uniform_beam_flap_frequencies(lam):
    r = twbgen.modes(uniform_beam(float(lam)), count=4)
    flap = [f * 2 * math.pi for f, lab in zip(r.frequencies_hz, r.labels) if lab.endswith("F")]
    assert flap[0] == pytest.approx(WRIGHT_1982[lam][0], rel=1e-3)
    assert flap[1] == pytest.approx(WRIGHT_1982[lam][1], rel=1e-3)


def test_flap_frequencies_rise_with_rotation(table_2_4_box):
    f = [twbgen.modes(table_2_4_box.with_overrides({"operating.omega": om}), count=6)
         for om in (0.0, 20.0, 40.0)]
    first_flap = [dict(zip(r.labels, r.frequencies_hz))["1F"] for r in f]
    assert first_flap[0] < first_flap[1] < first_flap[2]


def test_convergence_and_basis_equivalence(table_2_4_box):
    case = table_2_4_box
    ref = None
    previous = None
    history = []
    for N in (5, 7, 9, 11, 13, 15):
        f = np.array(twbgen.modes(case, count=4, trial_functions=N).frequencies_hz)
        history.append(f)
        if previous is not None:
            assert np.all(f <= previous * (1 + 1e-9))   # Ritz: monotone from above
        previous = f
    assert np.allclose(history[-1], history[-2], rtol=2e-4)
    legendre = np.array(twbgen.modes(case, count=6, trial_functions=7, basis="legendre").frequencies_hz)
    monomial = np.array(twbgen.modes(case, count=6, trial_functions=7, basis="monomial").frequencies_hz)
    assert np.allclose(legendre, monomial, rtol=1e-6, atol=0)


def test_structural_modes_are_scipys_and_fail_clearly():
    """``aeroelastic.structural_modes`` calls LAPACK's dsygvx directly: bit
    for bit ``scipy.linalg.eigh(K, M, subset_by_index=...)``; a mass matrix
    that is not positive definite, or NaN in the matrices, is a
    NumericalError naming it, not a LAPACK traceback."""
    import dataclasses

    import scipy.linalg as sla

    from twbgen.aeroelastic import structural_modes
    from twbgen.errors import NumericalError
    from twbgen.structure import structural_model
    for name in ("table_4_3_cas_m75", "nrel5mw_flutter", "barmby_40a"):
        s = structural_model(twbgen.load_case(example_path(name)))
        w2, phi = structural_modes(s, 6)
        ref = sla.eigh(s.K, s.M, subset_by_index=[0, 5])
        assert np.array_equal(w2, ref[0]) and np.array_equal(phi, ref[1])
    M = s.M.copy()
    M[0, :] = M[:, 0] = 0.0
    with pytest.raises(NumericalError, match="mass matrix is not positive definite"):
        structural_modes(dataclasses.replace(s, M=M), 6)
    M[0, 0] = np.nan
    with pytest.raises(NumericalError, match="NaN or inf"):
        structural_modes(dataclasses.replace(s, M=M), 6)
