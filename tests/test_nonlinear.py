"""Nonlinear reduced model: derived terms, generated kernels, projection.

The independent check: the linear + quadratic + cubic modal forces equal
finite-difference gradients of the strain energy evaluated *directly* by
quadrature of 1/2 D^T A D, with D written out here by hand from the thesis
(2-87..2-90), not taken from ``derive``.  ``python tests/test_nonlinear.py``
writes the truncation-slope figure docs/figures/lco_truncation_slope.png.
"""
from __future__ import annotations

import numpy as np
import pytest

from twbgen.case import example_path, load_case
from twbgen import nonlinear as nl


@pytest.fixture(scope="module")
def wing():
    """The -75 deg CAS wing (Table 4-3): every coupling of the CAS box."""
    case = load_case(example_path("table_4_3_cas_m75"), {"aero.model": "none"})
    return nl.reduced_model(case, condensation="none")


def field_values(struct, q):
    """u0', v0', w0', theta_x, theta_x', theta_y, theta_y', phi, phi', phi'' at
    the quadrature points for Galerkin coefficients q (all_shear)."""
    assert struct.variant == "all_shear"
    N = struct.trial_functions
    f = {name: i for i, name in enumerate(struct.fields)}

    def val(name, d):
        i = f[name]
        return np.einsum("kp,k->p", struct.B[i, d], q[i * N:(i + 1) * N])
    return (val("u0", 1), val("v0", 1), val("w0", 1), val("theta_x", 0), val("theta_x", 1),
            val("theta_y", 0), val("theta_y", 1), val("phi", 0), val("phi", 1), val("phi", 2))


def direct_energy(struct, q, trig="expanded"):
    """Strain energy 1/2 int D^T A D dz by quadrature, D of thesis 2-87..2-90:
    D1 = w0' + (u0'^2 + v0'^2)/2, D2 = theta_y + u0' cos + v0' sin,
    D3 = theta_x + v0' cos - u0' sin, D4 = theta_y' + phi'(v0' cos - u0' sin),
    D5 = theta_x' - phi'(u0' cos + v0' sin), D6 = phi', D7 = -phi'', D8 = phi'^2/2.
    ``trig="expanded"``: cos, sin by their polynomials to phi^3; "exact": numpy's.
    Works for complex q (no conjugation: analytic in q)."""
    u1, v1, w1, tx, tx1, ty, ty1, ph, ph1, ph2 = field_values(struct, q)
    if trig == "expanded":
        c, s = 1 - ph**2 / 2, ph - ph**3 / 6
    else:
        c, s = np.cos(ph), np.sin(ph)
    D = np.array([w1 + (u1**2 + v1**2) / 2, ty + u1 * c + v1 * s, tx + v1 * c - u1 * s,
                  ty1 + ph1 * (v1 * c - u1 * s), tx1 - ph1 * (u1 * c + v1 * s), ph1, -ph2, ph1**2 / 2])
    return 0.5 * np.einsum("p,ip,pij,jp->", struct.w, D, struct.a, D)


def graded_energy(struct, q, orders=(2, 3, 4), n=16):
    """Sum of the homogeneous parts of the given orders of the (polynomial)
    expanded energy: discrete Fourier transform over e^(2 pi i j/n) q."""
    roots = np.exp(2j * np.pi * np.arange(n) / n)
    vals = np.array([direct_energy(struct, r * q) for r in roots])
    return sum((vals * roots ** (-k)).sum().real / n for k in orders)


def fd_gradient(fun, eta, h):
    """Five-point central differences: exact for polynomials of degree <= 4."""
    g = np.empty(eta.size)
    for i in range(eta.size):
        e = np.zeros(eta.size)
        e[i] = h
        g[i] = (fun(eta - 2 * e) - 8 * fun(eta - e) + 8 * fun(eta + e) - fun(eta + 2 * e)) / (12 * h)
    return g


def random_state(model, twist_deg, seed=0):
    rng = np.random.default_rng(seed)
    eta = rng.standard_normal(model.m)
    return eta * np.radians(twist_deg) / abs(model.obs[1] @ eta)


def test_forces_equal_gradient_of_directly_quadratured_energy(wing):
    struct, Phi = wing.struct, wing.shapes
    for seed, twist in ((0, 10.0), (1, 25.0), (2, 5.0)):
        eta = random_state(wing, twist, seed)
        energy = lambda e: graded_energy(struct, Phi @ e)
        g = fd_gradient(energy, eta, 0.05 * np.abs(eta).max())
        linear = wing.omega2 * eta
        model = linear + wing.forces(eta)
        assert np.linalg.norm(model - g) <= 1e-6 * np.linalg.norm(g)
        # and the nonlinear part by itself
        nonlin = g - linear
        assert np.linalg.norm(wing.forces(eta) - nonlin) <= 1e-6 * np.linalg.norm(nonlin)
        assert np.linalg.norm(nonlin) > 1e-3 * np.linalg.norm(linear)


def test_cus_forces_equal_gradient_of_directly_quadratured_energy():
    """The same check for the CUS layup (extension-twist and bending-shear
    couplings instead of CAS's), -75 deg, the Table 4-3 box."""
    case = load_case(example_path("table_4_3_cas_m75"), {"aero.model": "none", "structure.box.layup": "CUS"})
    cus = nl.reduced_model(case, condensation="none")
    struct, Phi = cus.struct, cus.shapes
    a = np.abs(struct.a[0])
    assert a[1, 4] > 0 and a[0, 1] == 0 and a[4, 5] == 0   # CUS a25; CAS's a12, a56 absent
    eta = random_state(cus, 10.0, 4)
    g = fd_gradient(lambda e: graded_energy(struct, Phi @ e), eta, 0.05 * np.abs(eta).max())
    nonlin = g - cus.omega2 * eta
    assert np.linalg.norm(cus.forces(eta) - nonlin) <= 1e-6 * np.linalg.norm(nonlin)
    assert np.linalg.norm(nonlin) > 1e-3 * np.linalg.norm(g)


def truncation_errors(model, amplitudes, seed=3):
    """|f_model - grad E_exact| / |grad E_exact| at scaled random states
    (complex-step gradients of the untruncated energy)."""
    struct, Phi = model.struct, model.shapes
    base = random_state(model, 1.0, seed)
    errs = []
    for a in amplitudes:
        eta = a * base
        h = 1e-30
        g = np.array([direct_energy(struct, Phi @ (eta + 1j * h * np.eye(model.m)[i]), "exact").imag / h
                      for i in range(model.m)])
        f = model.omega2 * eta + model.forces(eta)
        errs.append(np.linalg.norm(f - g) / np.linalg.norm(g))
    return np.array(errs)


def test_truncation_error_shrinks_at_the_predicted_rate(wing):
    """The first omitted energy terms are of order 5 (sin to phi^3): the
    relative force error goes as amplitude^3 (the force itself as amplitude)."""
    amps = np.array([4.0, 2.0, 1.0, 0.5])          # tip twist of the base state, deg
    errs = truncation_errors(wing, amps)
    slope = np.polyfit(np.log(amps), np.log(errs), 1)[0]
    assert 2.7 < slope < 3.3, (slope, errs)


def test_linear_part_is_the_structural_stiffness(wing):
    struct, Phi = wing.struct, wing.shapes
    eta = random_state(wing, 3.0, 7)
    g = fd_gradient(lambda e: graded_energy(struct, Phi @ e, orders=(2,)), eta, 0.05 * np.abs(eta).max())
    assert np.allclose(g, Phi.T @ struct.K @ Phi @ eta, rtol=1e-8, atol=1e-8 * np.abs(g).max())


def test_box_inertia_and_centrifugal_potential_are_quadratic():
    """With zero first moments and no rotation the kinetic energy and the
    centrifugal potential have no cubic or quartic parts (derived), so a box
    wing at rest carries only the strain-energy nonlinearity; rotation or a
    mass-centre offset adds inertia terms (tests/test_nonlinear_inertia.py)."""
    import sympy as sp
    from derive import energy
    from derive import nonlinear as dnl
    L = dnl.graded_inertia_lagrangian()
    box = {energy.INERTIA["first_x"]: 0, energy.INERTIA["first_y"]: 0, energy.Omega: 0}
    assert all(sp.expand(L[n].subs(box)) == 0 for n in (3, 4))
    assert all(sp.expand(L[n].subs({energy.Omega: 0})) != 0 for n in (3, 4))
    assert all(sp.expand(L[n].subs({energy.INERTIA["first_x"]: 0, energy.INERTIA["first_y"]: 0})) != 0
               for n in (3, 4))
    case = load_case(example_path("table_4_5_aluminium"))
    from twbgen.structure import structural_model
    inertia = structural_model(case).inertia
    assert np.abs(inertia[:, 1:3]).max() <= 1e-12 * inertia[:, 0].max()


@pytest.mark.parametrize("variant", ["all_shear", "all_rigid", "ft_shear", "ft_rigid"])
def test_generated_inertia_coefficients_match_sympy(variant):
    """Generated inertia coefficient kernels against lambdify of the derived
    inertia term tables, at random inertia integrals, Omega and cf."""
    import sympy as sp
    from derive import energy
    from derive import nonlinear as dnl
    from twbgen_generated import nonlinear_projection as gen
    symbols, terms = dnl.inertia_force_terms(variant)
    assert tuple(symbols) == gen.INERTIA_SYMBOLS[variant]
    rng = np.random.default_rng(5)
    inertia = rng.uniform(0.1, 2.0, size=(6, len(energy.INERTIA_NAMES)))
    cf = rng.uniform(1.0, 50.0, size=6)
    omega = 2.3
    got = getattr(gen, "inertia_coefficients_" + variant)(inertia, omega, cf)
    args = [energy.INERTIA[n] for n in energy.INERTIA_NAMES] + [energy.Omega, energy.cf]
    for name, sig in gen.INERTIA_SIGNATURES.items():
        rows = terms[sig]
        table = gen.INERTIA_TERMS[variant][name]
        assert table.shape[0] == len(rows)
        for k, (a, d, v, acc, coeff) in enumerate(rows):
            assert tuple(table[k]) == (a, *d, *v, *acc)
            f = sp.lambdify(args, coeff, "numpy")
            want = f(*inertia.T, omega, cf) * np.ones(6)
            assert np.allclose(got[name][k], want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("variant", ["all_shear", "all_rigid", "ft_shear", "ft_rigid"])
def test_generated_coefficients_match_sympy(variant):
    """Generated coefficient kernels against lambdify of the derived term tables."""
    import sympy as sp
    from derive import nonlinear as dnl
    from twbgen_generated import nonlinear_projection as gen
    symbols, quad, cubic = dnl.force_terms(variant)
    assert gen.SYMBOLS[variant] == symbols
    assert [tuple(r) for r in gen.QUADRATIC[variant]] == [(a,) + idx for a, idx, _ in quad]
    assert [tuple(r) for r in gen.CUBIC[variant]] == [(a,) + idx for a, idx, _ in cubic]
    rng = np.random.default_rng(1)
    a = rng.standard_normal((3, 8, 8))
    a = a + a.transpose(0, 2, 1)
    kq, kc = getattr(gen, "coefficients_" + variant)(a)
    names = [sp.Symbol(f"a{i + 1}{j + 1}", real=True) for i in range(8) for j in range(i, 8)]
    vals = [a[:, i, j] for i in range(8) for j in range(i, 8)]
    for table, k in ((quad, kq), (cubic, kc)):
        f = sp.lambdify(names, [c for _, _, c in table], "numpy")
        ref = np.array([np.broadcast_to(v, (3,)) for v in f(*vals)])
        assert np.allclose(k, ref, rtol=1e-12, atol=1e-12)


def test_folded_tensors_and_numba_forces(wing):
    """Stored halves (r <= s <= t) give the same forces as the full sums, and
    the generated Numba evaluation agrees with einsum."""
    m = wing.m
    r, s, t = np.meshgrid(*(np.arange(m),) * 3, indexing="ij")
    assert np.all(wing.Q[:, r[:, :, 0] > s[:, :, 0]] == 0.0)
    assert np.all(wing.C[:, ~((r <= s) & (s <= t))] == 0.0)
    eta = random_state(wing, 10.0, 5)
    ref = np.einsum("irs,r,s->i", wing.Q, eta, eta) + np.einsum("irst,r,s,t->i", wing.C, eta, eta, eta)
    assert np.allclose(wing.forces(eta), ref, rtol=1e-12)
    rng = np.random.default_rng(0)
    full = rng.standard_normal((2, 3, 3, 3))
    e = rng.standard_normal(3)
    assert np.allclose(np.einsum("irst,r,s,t->i", nl.fold_cubic(full), e, e, e),
                       np.einsum("irst,r,s,t->i", full, e, e, e))
    fq = rng.standard_normal((2, 3, 3))
    assert np.allclose(np.einsum("irs,r,s->i", nl.fold_quadratic(fq), e, e), np.einsum("irs,r,s->i", fq, e, e))


def test_static_condensation_relaxes_the_locking():
    """A cantilever's free axial end relieves the stretching: with the axial
    directions condensed the released aluminium beam's energy exceeds the
    linear one by less than 60 % (the kept 1E mode stays as released);
    locked (modes only) it is three times the linear one."""
    case = load_case(example_path("table_4_5_aluminium"))
    cond = nl.reduced_model(case, condensation="axial")
    locked = nl.reduced_model(case, condensation="none")
    eta = nl.release_state(cond, -0.3)[:cond.m]
    linear = 0.5 * eta @ (cond.omega2 * eta)
    assert abs(cond.strain_energy(eta) / linear - 1) < 0.6
    assert locked.strain_energy(eta) / linear > 2.5
    # the condensed force is the gradient of the condensed energy
    h = 1e-6 * np.abs(eta).max()
    for model in (cond, nl.reduced_model(case, condensation="all")):
        g = np.array([(model.strain_energy(eta + h * e) - model.strain_energy(eta - h * e)) / (2 * h)
                      for e in np.eye(model.m)])
        assert np.allclose(g, model.omega2 * eta + model.forces(eta), rtol=1e-6, atol=1e-6 * np.abs(g).max())


if __name__ == "__main__":   # the truncation-slope figure of docs/nonlinear.md
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    case = load_case(example_path("table_4_3_cas_m75"), {"aero.model": "none"})
    model = nl.reduced_model(case, condensation="none")
    amps = np.geomspace(0.5, 30.0, 12)
    errs = truncation_errors(model, amps)
    slope = np.polyfit(np.log(amps[:8]), np.log(errs[:8]), 1)[0]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.loglog(amps, errs, "o-", label=f"truncated model vs exact trig (slope {slope:.2f})")
    ax.loglog(amps, errs[0] * (amps / amps[0]) ** 3, "k--", label="amplitude^3")
    ax.set(xlabel="tip twist of the random modal state (deg)", ylabel="relative force error",
           title="-75 deg CAS wing, m = 7")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig("docs/figures/lco_truncation_slope.png", dpi=110)
    print("slope", slope, "errors", dict(zip(amps.round(2), errs)))
