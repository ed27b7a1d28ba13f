"""Nonlinear reduced model in time: conservation, integrators, linear limit,
free transient of the Table 4-5 beam (thesis Table 4-6)."""
from __future__ import annotations

import numpy as np
import pytest

from twbgen import nonlinear as nl
from twbgen.aeroelastic import build_system
from twbgen.case import example_path, load_case


@pytest.fixture(scope="module")
def wing_case():
    return load_case(example_path("table_4_3_cas_m75"))


def first_mode_release(model, tip_flap):
    x0 = np.zeros(model.size)
    x0[0] = tip_flap / model.obs[0, 0]
    return x0


def test_energy_conserved_over_1000_periods():
    """Aero off, aluminium box (Table 4-5), m = 4 (1F, 1C, 2F, 1T): released
    in its first mode at 0.3 m tip flap plus 1 deg tip twist in 1T, total
    energy constant to 1e-6 over 1,000 periods of the first mode at the
    default RK4 step."""
    case = load_case(example_path("table_4_5_aluminium"))
    model = nl.reduced_model(case, modes=4)
    x0 = first_mode_release(model, 0.3)
    x0[3] = np.radians(1.0) / model.obs[1, 3]
    period = 2 * np.pi / np.sqrt(model.omega2[0])
    sim = nl.simulate(model, 1000 * period, x0=x0, save_dt=period / 7.3)
    assert sim.status == "ok"
    E = np.array([model.total_energy(x) for x in sim.states])
    assert np.abs(E / E[0] - 1).max() < 1e-6
    # the run is nonlinear: the cubic + quartic energy is not negligible
    eta = sim.states[:, :model.m]
    ratio = max(np.linalg.norm(model.forces(e)) / np.linalg.norm(model.omega2 * e) for e in eta[::50])
    assert ratio > 1e-3


def test_rk4_agrees_with_adaptive_integrator(wing_case):
    c = wing_case.with_overrides({"operating.speed": 112.0})
    model = nl.reduced_model(c)
    x0 = nl.initial_state(model, 1e-3)
    a = nl.simulate(model, 3.0, x0=x0, save_dt=0.01)
    b = nl.simulate(model, 3.0, x0=x0, save_dt=0.01, method="adaptive")
    n = min(a.t.size, b.t.size)
    assert np.allclose(a.t[:n], b.t[:n])
    scale = np.abs(b.tip_flap[:n]).max()
    assert np.abs(a.tip_flap[:n] - b.tip_flap[:n]).max() < 1e-6 * scale


def test_linear_part_is_the_flutter_system(wing_case):
    """Nonlinear terms off: the reduced model's eigenvalues are the linear
    flutter analysis's; on: the Jacobian of the generated right-hand side at
    rest is that same matrix."""
    c = wing_case.with_overrides({"operating.speed": 105.0})
    lin = nl.reduced_model(c, nonlinear=False)
    ref = np.sort_complex(np.linalg.eigvals(build_system(c).A))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(lin.A)), ref, rtol=1e-9, atol=1e-9)
    full = nl.reduced_model(c)
    h = 1e-7
    J = np.column_stack([(full.rhs(h * e) - full.rhs(-h * e)) / (2 * h) for e in np.eye(full.size)])
    assert np.allclose(J, lin.A, rtol=1e-6, atol=1e-6 * np.abs(lin.A).max())


def envelope_growth(sim):
    """Exponential growth rate of the tip-twist envelope (1/s), fitted over
    the second half of the record."""
    n = sim.t.size
    seg = np.array_split(np.arange(n // 2, n), 10)
    amp = np.array([np.ptp(sim.tip_twist[s]) for s in seg])
    tm = np.array([sim.t[s].mean() for s in seg])
    return np.polyfit(tm, np.log(amp), 1)[0]


def test_small_disturbances_stop_decaying_at_the_flutter_speed(wing_case):
    """Nonlinear terms on, modal coordinates 1e-6: the speed where the
    response stops decaying (zero envelope growth, interpolated) equals the
    linear flutter speed within 1 %."""
    from twbgen.flutter import flutter
    vf = flutter(wing_case, "speed", (95.0, 120.0), points=6).critical
    speeds = (0.995 * vf, 1.005 * vf)
    rates = []
    for v in speeds:
        c = wing_case.with_overrides({"operating.speed": v})
        sim = nl.simulate(nl.reduced_model(c), 8.0, save_dt=0.005)
        assert np.abs(sim.tip_twist).max() < 1e-3          # still in the small-disturbance range
        rates.append(envelope_growth(sim))
    assert rates[0] < 0 < rates[1]
    v0 = speeds[0] + (speeds[1] - speeds[0]) * (-rates[0]) / (rates[1] - rates[0])
    assert abs(v0 / vf - 1) < 0.01, (v0, vf, rates)


@pytest.fixture(scope="module")
def table_4_6_peaks():
    """Table 4-5 beam released from -0.3 m tip flap, aero off: the two largest
    peaks of the tip-flap PSD.  With the unkept directions condensed: the
    modes-only reduction locks the stretching and gives 13.8 / 74 Hz
    (docs/nonlinear.md)."""
    case = load_case(example_path("table_4_5_aluminium"))
    model = nl.reduced_model(case, condensation="all")
    x0 = nl.release_state(model, -0.3)
    sim = nl.simulate(model, 5.0, x0=x0, save_dt=2.5e-4)
    assert sim.status == "ok"
    from twbgen.lco import psd
    f, p = psd(sim.tip_flap, sim.t[1] - sim.t[0])
    loc = np.flatnonzero((p[1:-1] > p[:-2]) & (p[1:-1] >= p[2:])) + 1
    return sorted(f[loc[np.argsort(p[loc])[::-1][:2]]])


def test_table_4_6_first_transient_frequency(table_4_6_peaks):
    """Thesis Table 4-6: 10.07 Hz (ours 9.80 Hz)."""
    assert abs(table_4_6_peaks[0] / 10.07 - 1) < 0.05


@pytest.mark.xfail(strict=True, reason="second peak 60.2 Hz (our 2F at its linear frequency) vs the thesis's "
                   "56.8 Hz (+6 %): the thesis and NASTRAN put it below this beam's linear 2F; not explained")
def test_table_4_6_second_transient_frequency(table_4_6_peaks):
    assert abs(table_4_6_peaks[1] / 56.8 - 1) < 0.05


def test_compressible_and_sections_cases_linearize_to_the_flutter_system():
    """Indicial lag states (Table 4-12 wing, 14 per mode pair block) and a
    tabulated-section (``sections`` kind, flap-torsion, rigid shear) wing:
    the generated RHS linearizes to the flutter state matrix, and the
    nonlinear forces are active."""
    from twbgen.case import case_from_dict
    goland = case_from_dict({
        "title": "Goland-like sections wing",
        "structure": {"kind": "sections", "length": 6.096, "dofs": "flap-torsion",
                      "sections": {"stations": [0.0, 1.0], "mass": [35.71, 35.71],
                                   "torsional_inertia": [8.64, 8.64], "EI_flap": [9.77e6, 9.77e6],
                                   "GJ": [0.987e6, 0.987e6], "cg_offset": [0.183, 0.183]}},
        "aero": {"model": "wagner", "semi_chord": 0.914, "a": -0.34},
        "operating": {"speed": 120.0},
        "solver": {"trial_functions": 7, "modes": 4},
    })
    for case in (load_case(example_path("table_4_12_cas_m75"), {"operating.speed": 200.0}), goland):
        model = nl.reduced_model(case)
        ref = np.sort_complex(np.linalg.eigvals(build_system(case).A))
        assert np.allclose(np.sort_complex(np.linalg.eigvals(model.A)), ref, rtol=1e-8, atol=1e-8)
        h = 1e-7
        J = np.column_stack([(model.rhs(h * e) - model.rhs(-h * e)) / (2 * h) for e in np.eye(model.size)])
        assert np.allclose(J, model.A, rtol=1e-6, atol=1e-6 * np.abs(model.A).max())
        eta = np.full(model.m, 1e-2)
        assert np.linalg.norm(model.forces(eta)) > 1e-6 * np.linalg.norm(model.omega2 * eta)
        sim = nl.simulate(model, 0.5)
        assert sim.status == "ok"


def test_compressible_onset_at_the_flutter_mach_number():
    """Table 4-12 wing (indicial aerodynamics): small disturbances stop
    decaying at the linear flutter Mach number within 1 %."""
    from twbgen.flutter import flutter
    case = load_case(example_path("table_4_12_cas_m75"))
    mf = flutter(case, "mach", (0.5, 0.8), points=7).critical
    values = (0.995 * mf, 1.005 * mf)
    rates = [envelope_growth(nl.simulate(nl.reduced_model(case.with_overrides({"operating.mach": v})), 8.0,
                                         save_dt=0.005)) for v in values]
    assert rates[0] < 0 < rates[1]
    m0 = values[0] + (values[1] - values[0]) * (-rates[0]) / (rates[1] - rates[0])
    assert abs(m0 / mf - 1) < 0.01, (m0, mf, rates)


def test_compressible_onset_at_the_flutter_mach_number_minus_45():
    """Table 4-12 wing at -45 deg (indicial): small disturbances stop
    decaying at the linear flutter Mach number within 1 %.  Our first
    instability here is the weak 1C branch (M = 0.609, 23.5 rad/s, growth
    rate ~1.6 1/s per unit Mach; the 1F branch follows at 0.621), not the
    thesis's 0.73 / 34.56 rad/s (strict xfail in test_flutter_compressible.py).
    41 grid points: 7 miss the 1C crossing and report the 1F one.  The
    records are 40 s, fitted over 20-40 s: at this growth rate the first
    ~10 s are the decay of the nearby 1F branch beating against 1C (an 8 s
    record gives positive growth on both sides)."""
    from twbgen.flutter import flutter
    case = load_case(example_path("table_4_12_cas_m75"), {"structure.box.ply_angle_deg": -45.0})
    r = flutter(case, "mach", (0.5, 0.8), points=41)
    assert r.instability == "flutter"
    mf = r.critical
    values = (0.995 * mf, 1.005 * mf)
    rates = []
    for v in values:
        sim = nl.simulate(nl.reduced_model(case.with_overrides({"operating.mach": v})), 40.0, save_dt=0.005)
        assert sim.status == "ok" and np.abs(sim.tip_twist).max() < 1e-3
        rates.append(envelope_growth(sim))
    assert rates[0] < 0 < rates[1]
    m0 = values[0] + (values[1] - values[0]) * (-rates[0]) / (rates[1] - rates[0])
    assert abs(m0 / mf - 1) < 0.01, (m0, mf, rates)
