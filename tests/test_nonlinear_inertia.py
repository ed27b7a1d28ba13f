"""Nonlinear inertia of rotating blades and of sections whose mass centre is
off the reference axis (derive.nonlinear.inertia_forces, the reduced model's
velocity- and acceleration-dependent forces).

Independent checks: (1) the derived force tables against Lagrange's
equations of an explicit set of point masses with exact sin/cos, the order 2
and 3 parts extracted by a DFT in the amplitude; (2) the propeller moment in
closed form; (3) Jacobi's integral of the reduced model (rotating, aero off)
and its energy (mass-centre offset) conserved in time; (4) the linear limit of
a rotating blade equals the linear flutter system.
"""
from __future__ import annotations

import numpy as np
import pytest

from twbgen import nonlinear as nl
from twbgen.aeroelastic import build_system
from twbgen.case import case_from_dict, example_path, load_case

sp = pytest.importorskip("sympy")
from derive import energy  # noqa: E402
from derive import nonlinear as dnl  # noqa: E402


# A section as 5 point masses: (X, Y, warping omega, mass); its mass centre
# is off the axis and its principal axes are rotated, so every inertia
# integral the derivation uses is non-zero.
POINTS = ((0.31, 0.05, 0.012, 1.3), (-0.22, 0.11, -0.008, 0.9), (0.05, -0.14, 0.004, 1.1),
          (-0.37, -0.06, 0.010, 0.7), (0.12, 0.19, -0.015, 0.8))
OMEGA, CF, R0Z = 1.7, 23.0, 7.5


def point_inertia():
    """The 13 inertia integrals of ``POINTS`` (plane and axial moments alike)."""
    X, Y, w, m = (np.array(c) for c in zip(*POINTS))
    vals = {"mass": m.sum(), "first_x": (m * X).sum(), "first_y": (m * Y).sum(),
            "plane_xx": (m * X * X).sum(), "plane_yy": (m * Y * Y).sum(), "plane_xy": (m * X * Y).sum(),
            "warp": (m * w).sum(), "warp_x": (m * w * X).sum(), "warp_y": (m * w * Y).sum(),
            "warp_ww": (m * w * w).sum()}
    for k in ("xx", "yy", "xy"):
        vals["rot_" + k] = vals["plane_" + k]
    return vals


def exact_lagrange_forces():
    """``{(field, derivative): F}``: Lagrange's ``d/dt dL/dx' - dL/dx`` of the
    point masses' ``L = T - V_c`` with exact sin/cos, the time derivative
    taken along the explicit path ``x(t) = x + x' t + x'' t^2 / 2``."""
    q, r = energy.field_symbols()
    t = sp.Symbol("t")
    ph = q["phi"][0]
    L = 0
    for X, Y, w, m in POINTS:
        U = q["u0"][0] - Y * sp.sin(ph) - X * (1 - sp.cos(ph))
        V = q["v0"][0] + X * sp.sin(ph) - Y * (1 - sp.cos(ph))
        W = q["w0"][0] + X * q["theta_y"][0] + Y * q["theta_x"][0] - w * q["phi"][1]
        vel = (energy.rate(U) + OMEGA * (R0Z + W), energy.rate(V), energy.rate(W) - OMEGA * (X + U))
        Uz = q["u0"][1] - (Y * sp.cos(ph) + X * sp.sin(ph)) * q["phi"][1]
        Vz = q["v0"][1] + (X * sp.cos(ph) - Y * sp.sin(ph)) * q["phi"][1]
        L += m * (sum(c**2 for c in vel) / 2 - CF * (Uz**2 + Vz**2) / 2)
    path, speed = {}, {}
    for f in q:
        for k in range(energy.MAX_DERIVATIVE + 1):
            x, xd = q[f][k], r[f][k]
            xdd = dnl.acceleration_symbol(xd)
            path[x] = x + xd * t + xdd * t**2 / 2
            speed[xd] = xd + xdd * t
    forces = {}
    for i, f in enumerate(q):
        for k in range(energy.MAX_DERIVATIVE + 1):
            p = sp.diff(L, r[f][k]).subs({**path, **speed}, simultaneous=True)
            F = sp.diff(p, t).subs(t, 0) - sp.diff(L, q[f][k])
            forces[(i, k)] = F
    return forces


def test_inertia_forces_equal_point_mass_lagrange_equations():
    """Derived order 2 and 3 inertia forces (all six unknowns) = the order 2
    and 3 parts of the exact point-mass Lagrange forces, at a random state,
    to 1e-9 relative."""
    symbols, terms = dnl.inertia_force_terms("all_shear")
    q, r = energy.field_symbols()
    fields = list(q)
    rng = np.random.default_rng(3)
    state = {}
    for f in fields:
        for k in range(energy.MAX_DERIVATIVE + 1):
            state[q[f][k]] = rng.uniform(-0.3, 0.3)
            state[r[f][k]] = rng.uniform(-0.3, 0.3)
            state[dnl.acceleration_symbol(r[f][k])] = rng.uniform(-0.3, 0.3)
    exact = exact_lagrange_forces()
    allsyms = sorted(state, key=str)
    # order parts of F(eps * state) by a DFT on the unit circle (exact trig)
    K = 24
    eps = np.exp(2j * np.pi * np.arange(K) / K)
    inertia = {sp.Symbol(n, real=True): v for n, v in point_inertia().items()}
    subs_c = {**inertia, energy.Omega: OMEGA, energy.cf: CF}
    value = {"d": lambda key: state[q[fields[key[0]]][key[1]]],
             "v": lambda key: state[r[fields[key[0]]][key[1]]],
             "a": lambda key: state[dnl.acceleration_symbol(r[fields[key[0]]][key[1]])]}
    checked = 0
    for key, F in exact.items():
        fn = sp.lambdify(allsyms, F, "numpy")
        samples = np.array([fn(*(e * state[s] for s in allsyms)) for e in eps])
        # samples at eps_k = exp(+2 pi i k/K); fft's exp(-2 pi i k n/K) picks the eps^n part
        coeff = np.fft.fft(samples) / K
        parts = {n: coeff[n].real for n in (2, 3)}
        if key not in symbols:
            assert abs(parts[2]) < 1e-12 and abs(parts[3]) < 1e-12, key
            continue
        a = symbols.index(key)
        ours = {2: 0.0, 3: 0.0}
        for sig, rows in terms.items():
            for row_a, disp, vel, acc, c in rows:
                if row_a != a:
                    continue
                v = float(c.subs(subs_c))
                for idx, kind in ((disp, "d"), (vel, "v"), (acc, "a")):
                    for j in idx:
                        v *= value[kind](symbols[j])
                ours[sum(sig)] += v
        for n in (2, 3):
            assert abs(ours[n] - parts[n]) < 1e-9 * max(1.0, abs(parts[n])), (key, n, ours[n], parts[n])
        checked += 1
    assert checked == len(symbols) >= 8


def test_propeller_moment_closed_form():
    """Uniform twist of a rotating section: the torsional inertia force is
    ``-dT0/dphi`` with ``T0 = 1/2 Omega^2 (Ixx cos^2 + Iyy sin^2 - 2 Ixy sin cos)``
    (the tennis-racket moment ``Omega^2 ((Ixx - Iyy) sin cos + Ixy cos 2 phi)``):
    quadratic ``-2 Omega^2 Ixy phi^2``, cubic ``-2/3 Omega^2 (Ixx - Iyy) phi^3``."""
    symbols, terms = dnl.inertia_force_terms("all_shear")
    a = symbols.index((5, 0))
    Om, Ixx, Iyy, Ixy = (energy.Omega, energy.INERTIA["plane_xx"], energy.INERTIA["plane_yy"],
                         energy.INERTIA["plane_xy"])
    quad = [c for row_a, d, v, acc, c in terms[(2, 0, 0)] if row_a == a and d == (a, a)]
    cubic = [c for row_a, d, v, acc, c in terms[(3, 0, 0)] if row_a == a and d == (a, a, a)]
    assert sp.simplify(quad[0] + 2 * Om**2 * Ixy) == 0
    assert sp.simplify(cubic[0] + sp.Rational(2, 3) * Om**2 * (Ixx - Iyy)) == 0


def test_box_without_rotation_has_no_inertia_nonlinearity():
    """A box (mass centre on the axis) at rest: every inertia tensor vanishes,
    so the strain-energy model of the non-rotating wings is unchanged."""
    case = load_case(example_path("table_4_3_cas_m75"))
    model = nl.reduced_model(case, modes=4)
    assert model.inertia == {} and model.inertia_flags == 0


@pytest.fixture(scope="module")
def blade_case():
    return load_case(example_path("table_4_8_blade_m75"))


@pytest.mark.parametrize("aero", ["wagner", "mixed"])
def test_rotating_blade_linearizes_to_the_flutter_system(blade_case, aero):
    """Nonlinear terms off, rotating box blade at 3 rad/s (Wagner; mixed:
    indicial lag states on the outboard span above the switch Mach): the
    reduced model's eigenvalues are the linear flutter analysis's; on, the
    Jacobian of the RHS at rest is the same matrix and the gyroscopic
    tensors are active."""
    case = blade_case.with_overrides({"solver.modes": 5, "aero.model": aero})
    lin = nl.reduced_model(case, nonlinear=False)
    ref = np.sort_complex(np.linalg.eigvals(build_system(case).A))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(lin.A)), ref, rtol=1e-8, atol=1e-8)
    model = nl.reduced_model(case)
    assert model.inertia_flags == 1 and {"G2", "G3"} <= set(model.inertia)
    h = 1e-6
    J = np.column_stack([(model.rhs(h * e) - model.rhs(-h * e)) / (2 * h) for e in np.eye(model.size)])
    assert np.allclose(J, model.A, rtol=1e-6, atol=1e-6 * np.abs(model.A).max())


def release(model, tip_flap, tip_twist_deg):
    """At rest, ``tip_flap`` (m) in the mode with the largest tip flap plus
    ``tip_twist_deg`` in the mode with the largest tip twist."""
    x0 = np.zeros(model.size)
    i = int(np.argmax(np.abs(model.obs[0])))
    x0[i] = tip_flap / model.obs[0, i]
    j = int(np.argmax(np.abs(model.obs[1])))
    x0[j] += np.radians(tip_twist_deg) / model.obs[1, j]
    return x0


def jacobi_drift(model, x0, periods, dt=None, samples=400):
    period = 2 * np.pi / np.sqrt(model.omega2[0])
    sim = nl.simulate(model, periods * period, x0=x0, dt=dt, save_dt=periods * period / samples)
    assert sim.status == "ok"
    E = np.array([model.total_energy(x) for x in sim.states])
    return np.abs(E / E[0] - 1).max(), sim


def velocity_forces(model, eta, etad):
    t = {k: model.inertia.get(k) for k in ("G2", "G3", "P2", "P3")}
    terms = (("G2", "irs,r,s->i", (eta, etad)), ("G3", "irst,r,s,t->i", (eta, eta, etad)),
             ("P2", "irs,r,s->i", (etad, etad)), ("P3", "irst,r,s,t->i", (eta, etad, etad)))
    return sum((np.einsum(spec, t[k], *args) for k, spec, args in terms if t[k] is not None),
               np.zeros(model.m))


def test_rotating_blade_gyroscopic_forces_do_no_work(blade_case):
    """The nonlinear Coriolis forces of the rotating box blade are
    gyroscopic: ``eta' . f(eta, eta') = 0`` at random states (to 1e-10 of
    ``|eta'| |f|``), and they are not zero."""
    model = nl.reduced_model(blade_case.with_overrides({"solver.modes": 6}))
    rng = np.random.default_rng(7)
    scale = 1.0 / np.abs(model.obs[0]).max()          # ~1 m of tip flap per mode
    for _ in range(5):
        eta, etad = rng.normal(size=(2, model.m)) * scale
        f = velocity_forces(model, eta, etad)
        assert np.linalg.norm(f) > 0
        assert abs(etad @ f) < 1e-10 * np.linalg.norm(etad) * np.linalg.norm(f)


def test_rotating_blade_conserves_jacobi_integral(blade_case):
    """Aero off, rotating box blade at 3 rad/s, m = 4, released at 1 m tip
    flap in the flap-twist mode plus 2 deg tip twist: Jacobi's integral
    (``T2 - T0 + V``) is constant to 1e-6 over 100 periods of the first mode
    at a 5e-4 s step (the nonlinear stiffening raises the frequencies above
    what the default step, set from the linear system, resolves to 1e-6)."""
    case = blade_case.with_overrides({"aero.model": "none", "solver.modes": 4})
    model = nl.reduced_model(case)
    assert model.inertia_flags == 1
    x0 = release(model, 1.0, 2.0)
    drift, sim = jacobi_drift(model, x0, 100, dt=5e-4)
    assert drift < 1e-6
    # the run is nonlinear: cubic + quartic energy not negligible
    ratio = max(np.linalg.norm(model.forces(e)) / np.linalg.norm(model.omega2 * e)
                for e in sim.states[::20, :model.m])
    assert ratio > 1e-2


def offset_case(omega, dofs="flap-torsion"):
    """Flap-torsion `sections` wing with a mass-centre offset (Goland-like).
    EI_edge is given (10 x EI_flap): left out it stands in as 1e6 x EI_flap,
    and the chordwise curvature ``phi' v0'`` (D4) of a bent, twisted section
    then locks the flap-torsion motion (nonlinear forces 1e4 x the linear
    ones at 0.1 m of tip flap)."""
    return case_from_dict({
        "title": "sections wing with cg offset",
        "structure": {"kind": "sections", "length": 6.096, "dofs": dofs,
                      "sections": {"stations": [0.0, 1.0], "mass": [35.71, 35.71],
                                   "torsional_inertia": [8.64, 8.64], "flap_inertia": [0.64, 0.64],
                                   "edge_inertia": [8.0, 8.0], "EI_flap": [9.77e6, 9.77e6],
                                   "EI_edge": [9.77e7, 9.77e7], "GJ": [0.987e6, 0.987e6],
                                   "EA": [5e9, 5e9],
                                   "cg_offset": [0.183, 0.183]}},
        "aero": {"model": "none"},
        "operating": {"omega": omega, "hub_radius": 1.0},
        "solver": {"trial_functions": 7, "modes": 4},
    })


@pytest.mark.parametrize("omega,dofs", [(0.0, "flap-torsion"), (4.0, "flap-torsion"), (4.0, "all")])
def test_mass_offset_conserves_energy(omega, dofs):
    """Mass-centre offset (nonlinear mass and velocity-squared forces; with
    rotation also gyroscopic and centrifugal ones): energy (Jacobi's integral
    when rotating, with ``1/2 eta'^T Mn(eta) eta'``) constant to 1e-6 over 50
    periods of the first mode from a 0.1 m tip flap and 2 deg tip twist, at a
    third of the default step (at the default step the all-unknowns wing
    drifts by 1.2e-4 with or without the inertia terms: RK4's error on the
    stiffened nonlinear modes, not the inertia terms)."""
    model = nl.reduced_model(offset_case(omega, dofs).with_overrides({"solver.modes": 5}))
    assert model.inertia_flags == 3
    x0 = release(model, 0.1, 2.0)
    t_end = 50 * 2 * np.pi / np.sqrt(model.omega2[0])
    drift, _ = jacobi_drift(model, x0, 50, dt=model.default_step(t_end) / 3)
    assert drift < 1e-6


@pytest.mark.parametrize("dofs", ["flap-torsion", "all"])
def test_velocity_forces_follow_from_the_nonlinear_mass(dofs):
    """Mass-centre offset at rest: the velocity-squared forces are the
    Lagrange terms of ``T = 1/2 eta'^T Mn(eta) eta'``,
    ``(dMn/deta . eta') eta' - 1/2 eta'^T dMn/deta eta'`` (by finite
    differences of ``Mn``), and ``Mn`` is symmetric."""
    model = nl.reduced_model(offset_case(0.0, dofs).with_overrides({"solver.modes": 5}))
    rng = np.random.default_rng(2)
    m, h = model.m, 1e-6
    for _ in range(3):
        eta, etad = rng.normal(size=(2, m))
        Mn = model.nonlinear_mass(eta)
        assert np.abs(Mn).max() > 0 and np.allclose(Mn, Mn.T, atol=1e-14 * np.abs(Mn).max())
        dM = np.array([(model.nonlinear_mass(eta + h * e) - model.nonlinear_mass(eta - h * e)) / (2 * h)
                       for e in np.eye(m)])
        lagrange = np.einsum("kis,k,s->i", dM, etad, etad) - 0.5 * np.einsum("iks,k,s->i", dM, etad, etad)
        assert np.allclose(velocity_forces(model, eta, etad), lagrange, rtol=1e-7,
                           atol=1e-8 * np.abs(lagrange).max())


def critical_mode_growth(model, sim):
    """Growth rate (1/s) of the response's component along the least stable
    eigenvector of the linear part: ``c(t) = w^T x(t)``, ``w`` its left
    eigenvector (the other modes drop out of ``c`` exactly in the linear
    range), fitted as ``log |c|`` against time."""
    lam, W = np.linalg.eig(model.A.T)
    k = int(np.argmax(lam.real))
    c = sim.states @ W[:, k]
    return np.polyfit(sim.t, np.log(np.abs(c)), 1)[0], lam[k].real


def test_rotating_blade_onset_at_the_flutter_rotor_speed(blade_case):
    """Rotating -75 deg box blade (Table 4-8/4-9, Wagner, m = 9, nonlinear
    inertia and strain terms on), modal coordinates 1e-6: the rotor speed at
    which small disturbances stop decaying equals the linear flutter rotor
    speed within 1 % (ours 2.572 rad/s; the thesis's 3.26 is a difference of
    the linear model, docs/validation_compressible_blade.md).  This blade's
    flutter branch is extremely weak (growth 2.9e-6 1/s at 1.005 x the
    flutter rotor speed), far below what a tip-twist envelope over a run
    can resolve against the other, decaying modes, so the growth is
    measured on the critical eigenvector's component."""
    from twbgen.flutter import flutter
    wf = flutter(blade_case, "omega", (2.3, 2.9), points=5).critical
    assert abs(wf - 2.5716) < 0.01
    values = (0.995 * wf, 1.005 * wf)
    rates = []
    for v in values:
        model = nl.reduced_model(blade_case.with_overrides({"operating.omega": v}))
        assert model.inertia_flags == 1
        sim = nl.simulate(model, 40.0, save_dt=0.05)
        assert sim.status == "ok" and np.abs(sim.tip_twist).max() < 1e-5
        rate, linear = critical_mode_growth(model, sim)
        assert abs(rate - linear) < 0.05 * abs(linear), (rate, linear)
        rates.append(rate)
    assert rates[0] < 0 < rates[1]
    w0 = values[0] + (values[1] - values[0]) * (-rates[0]) / (rates[1] - rates[0])
    assert abs(w0 / wf - 1) < 0.01, (w0, wf, rates)
