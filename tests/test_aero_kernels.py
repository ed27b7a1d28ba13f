"""Generated aerodynamic kernels against their SymPy expressions."""
import pathlib

import numpy as np
import pytest
import sympy as sp

from derive import aero, produce_aero
from twbgen.basis import basis_values, gauss_points
from twbgen_generated import aero_indicial, aero_wagner

KERNELS = {"wagner": aero_wagner, "indicial": aero_indicial}
ROOT = pathlib.Path(__file__).resolve().parent.parent


def random_point(model, rng):
    vals = {"rho": rng.uniform(0.5, 1.5), "b": rng.uniform(0.1, 2.0), "U": rng.uniform(5, 300),
            "a": rng.uniform(-0.6, 0.6), "C": rng.uniform(3.0, 8.0)}
    lam = rng.uniform(-0.8, 0.8)
    vals["sinL"], vals["cosL"] = np.sin(lam), np.cos(lam)
    for name in aero.POINT_ARGS[model][7:]:
        vals[name] = rng.uniform(-1.5, 1.5)
    return [vals[n] for n in aero.POINT_ARGS[model]]


@pytest.mark.parametrize("model", ["wagner", "indicial"])
def test_coefficients_equal_lambdify(model):
    slots, exprs, syms = produce_aero.expressions(model)
    assert tuple(KERNELS[model].SLOTS) == tuple(slots)
    ref = sp.lambdify(syms, exprs, modules="math")
    kernel = getattr(KERNELS[model], f"{model}_coefficients")
    rng = np.random.default_rng(3)
    for _ in range(25):
        args = random_point(model, rng)
        np.testing.assert_allclose(kernel(*args), ref(*args), rtol=1e-12, atol=1e-12)
        # plain floats take the one-point path (_point_factors_float)
        np.testing.assert_allclose(kernel(*map(float, args)), ref(*args), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("model", ["wagner", "indicial"])
def test_alike_strips_take_the_float_path(model):
    """Strips all alike (a uniform wing in a uniform flow) take the one-point
    path on floats, repeated: the coefficients of the arrays to round-off
    (the one-point sums may associate differently), and bit for bit where
    the bench cases' do; a strip that differs takes the arrays' path."""
    kernel = KERNELS[model]
    rng = np.random.default_rng(11)
    rho, b, U, a, C, sinL, cosL, *rest = random_point(model, rng)
    P = 6
    w = rng.uniform(0.1, 1.0, P)
    per_point = [np.full(P, x) for x in (b, U, a, C)]
    extra = ()
    if model == "indicial":
        nl = aero.INDICIAL_LAGS
        extra = (np.repeat(rng.uniform(-1, 1, (1, 4, nl + 2)), P, 0), np.repeat(rng.uniform(0.01, 3.0, (1, nl)), P, 0))
    c = kernel.coefficients_at_points(w, rho, *per_point, sinL, cosL, *extra)
    X = np.empty((len(kernel.INPUTS), P))          # INPUTS[0] = "1"
    X[0] = 1.0
    if model == "indicial":
        X[1:1 + extra[0][0].size] = extra[0].reshape(P, -1).T
        X[1 + extra[0][0].size:] = extra[1].T
    arrays = kernel.distinct_coefficients(rho, *per_point, sinL, cosL, X)
    np.testing.assert_allclose(c, arrays, rtol=1e-14, atol=1e-300)
    assert np.all(c == c[:, :1])
    per_point[0] = per_point[0] * np.linspace(1.0, 1.1, P)      # a tapered chord: not alike
    c = kernel.coefficients_at_points(w, rho, *per_point, sinL, cosL, *extra)
    assert np.array_equal(c, kernel.distinct_coefficients(rho, *per_point, sinL, cosL, X))


@pytest.mark.parametrize("model", ["wagner", "indicial"])
def test_assembly_equals_direct_quadrature(model):
    """Assembly kernel vs. a plain quadrature of the lambdified coefficients,
    with semi-chord, speed, offset and slope varying along the span."""
    slots, exprs, syms = produce_aero.expressions(model)
    ref = sp.lambdify(syms, exprs, modules="math")
    L, N, npts = 7.0, 4, 9
    z, w = gauss_points(L, npts)
    # distinct trial functions per field (v0 slope-clamped, phi, lag fields)
    B = np.ascontiguousarray(np.stack([basis_values("legendre", N, z, L, derivatives=1, clamped_slope=True),
                                       basis_values("legendre", N, z, L, derivatives=1),
                                       basis_values("monomial", N, z, L, derivatives=1)]))
    rng = np.random.default_rng(5)
    b_q = 1.0 - 0.05 * z
    U_q = 40.0 + 3.0 * z
    a_q = -0.2 + 0.03 * z
    C_q = 6.0 - 0.1 * z
    rho, lam = 1.1, 0.3
    nl = aero.INDICIAL_LAGS
    A_q = rng.uniform(-1, 1, (npts, 4, nl + 2))
    lam_q = rng.uniform(0.01, 3.0, (npts, nl))
    active = np.ones(npts, dtype=bool)
    active[1] = False
    nl = len(KERNELS[model].LAGS)
    out = {"Ma": np.zeros((2 * N, 2 * N)), "Ca": np.zeros((2 * N, 2 * N)), "Ka": np.zeros((2 * N, 2 * N)),
           "G": np.zeros((2 * N, (nl + 1) * N)), "S2": np.zeros(((nl + 1) * N, 2 * N)),
           "S1": np.zeros(((nl + 1) * N, 2 * N)), "S0": np.zeros(((nl + 1) * N, 2 * N)),
           "Lam": np.zeros(((nl + 1) * N, (nl + 1) * N))}
    args = [B, w, rho, b_q, U_q, a_q, C_q, np.sin(lam), np.cos(lam)]
    if model == "indicial":
        args += [A_q, lam_q]
    getattr(KERNELS[model], f"{model}_assemble")(*args, active, 1, *out.values())
    # the one-strip path (plain floats) summed strip by strip gives the same
    one = {k: np.zeros_like(v) for k, v in out.items()}
    for p in range(npts):
        sl = slice(p, p + 1)
        pargs = [B[..., sl].copy(), w[sl].copy(), rho, b_q[sl].copy(), U_q[sl].copy(), a_q[sl].copy(),
                 C_q[sl].copy(), np.sin(lam), np.cos(lam)]
        if model == "indicial":
            pargs += [A_q[sl].copy(), lam_q[sl].copy()]
        getattr(KERNELS[model], f"{model}_assemble")(*pargs, active[sl].copy(), 1, *one.values())
    for k in out:
        np.testing.assert_allclose(one[k], out[k], rtol=1e-12, atol=1e-12 * max(1.0, np.abs(out[k]).max()))
    # the per-point shares in one call: each strip's share is its own assembly
    kernel = KERNELS[model]
    shapes = [v.shape for v in out.values()]
    c = kernel.coefficients_at_points(*args[1:])
    columns, values = kernel.shares_by_point(c, B, w, active, 1, shapes)
    assert len(np.unique(columns)) == len(columns)
    flat_out = np.concatenate([v.ravel() for v in out.values()])
    np.testing.assert_allclose(values.sum(axis=0), flat_out[columns], rtol=1e-12,
                               atol=1e-12 * np.abs(flat_out).max())
    rest = np.ones(flat_out.size, bool)
    rest[columns] = False
    assert np.all(flat_out[rest] == 0.0)             # every filled entry is listed
    for p in (0, 1, npts - 1):
        sl = slice(p, p + 1)
        pargs = [B[..., sl].copy(), w[sl].copy(), rho, b_q[sl].copy(), U_q[sl].copy(), a_q[sl].copy(),
                 C_q[sl].copy(), np.sin(lam), np.cos(lam)]
        if model == "indicial":
            pargs += [A_q[sl].copy(), lam_q[sl].copy()]
        alone = {k: np.zeros_like(v) for k, v in out.items()}
        getattr(kernel, f"{model}_assemble")(*pargs, active[sl].copy(), 1, *alone.values())
        flat_alone = np.concatenate([v.ravel() for v in alone.values()])
        np.testing.assert_allclose(values[p], flat_alone[columns], rtol=1e-12,
                                   atol=1e-12 * max(1.0, np.abs(flat_alone).max()))
    lam_start = sum(int(np.prod(s)) for s in shapes[:-1])
    decay_only = columns >= lam_start                  # the Lam entries are the last output's
    assert np.all(values[1, ~decay_only] == 0.0) and np.abs(values[1, decay_only]).max() > 0.0  # inactive strip
    expect = {k: np.zeros_like(v) for k, v in out.items()}
    fidx = {"v": 0, "p": 1}
    lag = 2
    name = {"M": "Ma", "C": "Ca", "K": "Ka"}
    for p in range(npts):
        point = [rho, b_q[p], U_q[p], a_q[p], C_q[p], np.sin(lam), np.cos(lam)]
        if model == "indicial":
            point += list(A_q[p].ravel()) + list(lam_q[p])
        coeffs = ref(*point)
        for (op, row, col), c in zip(slots, coeffs):
            if op != "Lam" and not active[p]:
                continue
            if op in name:
                (f, dz) = col
                blk = expect[name[op]][fidx[row] * N:(fidx[row] + 1) * N, fidx[f] * N:(fidx[f] + 1) * N]
                blk += w[p] * c * np.outer(B[fidx[row], 0, :, p], B[fidx[f], dz, :, p])
            elif op == "G":
                j = 1 + col
                expect["G"][fidx[row] * N:(fidx[row] + 1) * N, j * N:(j + 1) * N] += \
                    w[p] * c * np.outer(B[fidx[row], 0, :, p], B[lag, 0, :, p])
            elif op == "Lam":
                j = 1 + row
                expect["Lam"][j * N:(j + 1) * N, j * N:(j + 1) * N] += \
                    w[p] * c * np.outer(B[lag, 0, :, p], B[lag, 0, :, p])
            else:
                (f, dz) = col
                j = 1 + row
                expect[op][j * N:(j + 1) * N, fidx[f] * N:(fidx[f] + 1) * N] += \
                    w[p] * c * np.outer(B[lag, 0, :, p], B[fidx[f], dz, :, p])
    for k in out:
        np.testing.assert_allclose(out[k], expect[k], rtol=1e-11, atol=1e-9 * max(1.0, np.abs(expect[k]).max()))
    assert np.abs(out["Lam"][:N]).max() == 0.0          # lag0 = 1 leaves field 0 alone


def test_generated_files_in_sync():
    for name, text in produce_aero.produce().items():
        assert (ROOT / "generated" / name).read_text() == text, f"regenerate generated/{name}"


@pytest.mark.parametrize("model", ["wagner", "indicial"])
def test_term_tables_rebuild_virtual_work(model):
    """The tables hold every term of L dv0 + M dphi (4-15) and of the lag
    equations, with the documented signs."""
    tabs = aero.term_tables(model)
    st = aero.strip(model)
    dv, dp = sp.symbols("dv0 dphi", real=True)
    test = {"v": dv, "p": dp}
    lags = [B for B, _p, _s in st.lags]
    rebuilt = 0
    for op, order in (("M", 2), ("C", 1), ("K", 0)):
        for row, (f, dz), c in tabs[op]:
            rebuilt -= c * aero.atom(f, dz, order) * test[row]
    for row, j, c in tabs["G"]:
        rebuilt += c * lags[j] * test[row]
    assert sp.simplify(rebuilt - aero.virtual_work(model, dv, dp)) == 0
    for j, (B, pole, forcing) in enumerate(st.lags):
        s = sum(c * aero.atom(f, dz, int(op[1])) for op in ("S2", "S1", "S0")
                for row, (f, dz), c in tabs[op] if row == j)
        assert sp.simplify(s - forcing) == 0
        assert [c for r, _c, c in tabs["Lam"] if r == j] == [pole]


@pytest.mark.parametrize("model", ["wagner", "indicial"])
def test_speed_powers_are_the_coefficients_scaling(model):
    """``SPEED_POWER[k]`` (SymPy's degree in U) against the numbers: every
    distinct coefficient scales as ``c(t U) = t^power c(U)``."""
    kernel = KERNELS[model]
    assert kernel.SPEED_POWER.shape == (kernel.ENTRY_START.size,) and set(kernel.SPEED_POWER) <= {0, 1, 2}
    rng = np.random.default_rng(5)
    args = random_point(model, rng)
    iU = aero.POINT_ARGS[model].index("U")
    flow = args[:7]
    X = np.array([1.0] + args[7:])
    c1 = kernel.distinct_coefficients(*flow, X)
    scaled = list(flow)
    scaled[iU] *= 3.0
    c3 = kernel.distinct_coefficients(*scaled, X)
    np.testing.assert_allclose(c3, 3.0 ** kernel.SPEED_POWER * c1, rtol=1e-13, atol=1e-300)


def test_wagner_parts_by_speed_power_sum_to_the_assembly():
    """``wagner_by_speed_power``: sum_d U^d parts[d] is the assembly at a
    uniform U (one quadrature at U = 1 instead of fits at several speeds), and
    with the weights w r^2 the Omega^2 r^2 share of U^2 on a rotating blade."""
    from twbgen.aero import operators as ao
    z = np.linspace(0.1, 9.9, 40)
    w = np.full(40, 0.25)
    b, a, cl = 0.5 + 0.02 * z, -0.2 + 0.01 * z, np.full(40, 6.0)
    parts = ao.wagner_by_speed_power("legendre", 5, 10.0, z, w, b, a, cl, sweep=0.3, density=1.1)
    for U in (7.0, 37.3, 250.0):
        ref = ao.assemble("wagner", "legendre", 5, 10.0, z, w, b, U, np.zeros(40), a, cl, sweep=0.3, density=1.1)
        for k in ("Ma", "Ca", "Ka", "G", "S2", "S1", "S0", "Lam"):
            got = sum(U ** d * getattr(p, k) for d, p in enumerate(parts))
            np.testing.assert_allclose(got, getattr(ref, k), rtol=1e-13, atol=1e-13 * np.abs(getattr(ref, k)).max())
        np.testing.assert_array_equal(parts[0].E, ref.E)
        assert parts[0].lag_names == ref.lag_names
    # strips at different speeds: the U^2 part with weights w r^2 is the Omega^2 piece
    r = 3.0 + z
    (p2r,) = ao.wagner_by_speed_power("legendre", 5, 10.0, z, w, b, a, cl, sweep=0.3, density=1.1,
                                      weights=w * r * r, powers=(2,))
    omega = 1.7
    U2 = ao.assemble("wagner", "legendre", 5, 10.0, z, w, b, omega * r, np.zeros(40), a, cl, sweep=0.3, density=1.1)
    np.testing.assert_allclose(omega ** 2 * p2r.Ka, U2.Ka, rtol=1e-13, atol=1e-13 * np.abs(U2.Ka).max())


def test_flat_sums_by_speed_power_are_the_grouped_assemblies():
    """``flat_sums_by_speed_power``: each (power, weights) row is bit for bit
    ``assemble_by_speed_power`` with those weights, flattened (one stacked
    quadrature for all rows), swept (every coefficient live) or not (the
    sweep's terms zero, their products skipped), signs of zeros included."""
    from twbgen.aero import operators as ao
    z, w = gauss_points(9.0, 12)
    B = ao._field_basis(None, "legendre", 4, z, 9.0)
    rng = np.random.default_rng(3)
    N, nl = B.shape[2], len(aero_wagner.LAGS)
    weights = (w, w * (1.5 + z) ** 2)
    wanted = ((0, 0), (2, 0), (2, 1), (1, 1))
    shapes = ao.operator_shapes(N, nl)
    for sinL, cosL in ((0.2, 0.98), (0.0, 1.0)):
        c = aero_wagner.coefficients_at_points(w, 1.1, 0.5 + 0.02 * z, np.ones(z.size), -0.2 + 0.01 * z,
                                               rng.uniform(5.0, 6.5, z.size), sinL, cosL)
        sums = aero_wagner.flat_sums_by_speed_power(c, B, weights, np.ones(z.size, bool), 0, wanted, shapes)
        for (d, s), got in zip(wanted, sums):
            outs = [ao._zero_operators(N, nl) if g == d else None for g in ao.SPEED_POWERS]
            aero_wagner.assemble_by_speed_power(c, B, weights[s], np.ones(z.size, bool), 0, outs)
            expected = np.concatenate([x.ravel() for x in outs[d]])
            np.testing.assert_array_equal(got, expected)
            np.testing.assert_array_equal(np.signbit(got), np.signbit(expected))
    assert [x.shape for x in ao._zero_operators(N, nl)] == shapes


def test_grouped_assembly_is_the_assembly_of_each_group():
    """``assemble_by_speed_power`` sums each power's products alone: bit for
    bit the plain assembly with the other powers' coefficients set to zero
    (the grouped sums leave those products out instead of adding zeros)."""
    from twbgen.aero import operators as ao
    z, w = gauss_points(9.0, 12)
    B = ao._field_basis(None, "legendre", 4, z, 9.0)
    rng = np.random.default_rng(7)
    c = aero_wagner.coefficients_at_points(w, 1.1, 0.5 + 0.02 * z, np.ones(z.size), -0.2 + 0.01 * z,
                                           rng.uniform(5.0, 6.5, z.size), 0.2, 0.98)
    N, nl = B.shape[2], len(aero_wagner.LAGS)
    outs = [ao._zero_operators(N, nl) for _ in ao.SPEED_POWERS]
    aero_wagner.assemble_by_speed_power(c, B, w, np.ones(z.size, bool), 0, outs)
    for d in ao.SPEED_POWERS:
        ref = ao._zero_operators(N, nl)
        aero_wagner.assemble_terms(np.where((aero_wagner.SPEED_POWER == d)[:, None], c, 0.0), B, w,
                                   np.ones(z.size, bool), 0, ref)
        for got, expected in zip(outs[d], ref):
            np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("model", ["wagner", "indicial"])
def test_coefficient_multiples_hold_at_random_points(model):
    """``c[k] = MULTIPLE[k] c[MULTIPLE_OF[k]]`` (derived symbolically,
    ``produce_aero.coefficient_multiples``) against the numbers; Wagner's are
    Jones's lag-field weights and decay rates (0.165, 0.335; 0.0455, 0.3)
    on the circulatory damping coefficients, the indicial model has none
    (its lag coefficients are per-point inputs)."""
    kernel = KERNELS[model]
    assert kernel.MULTIPLE_OF.shape == kernel.MULTIPLE.shape == (kernel.ENTRY_START.size,)
    assert np.all(kernel.MULTIPLE_OF <= np.arange(kernel.MULTIPLE_OF.size))
    rng = np.random.default_rng(11)
    for _ in range(10):
        args = random_point(model, rng)
        c = kernel.distinct_coefficients(*args[:7], np.array([1.0] + args[7:]))
        np.testing.assert_allclose(c, kernel.MULTIPLE * c[kernel.MULTIPLE_OF], rtol=1e-14, atol=0.0)
    families = {k: (int(j), float(r)) for k, (j, r) in enumerate(zip(kernel.MULTIPLE_OF, kernel.MULTIPLE)) if j != k}
    if model == "indicial":
        assert families == {}
    else:
        assert families == {16: (3, 0.165), 17: (3, 0.335), 18: (7, 0.165), 19: (7, 0.335),
                            26: (25, pytest.approx(0.3 / 0.0455, rel=1e-15))}


@pytest.mark.parametrize("sinL, cosL", [(0.0, 1.0), (0.2, 0.98)])
def test_distinct_shares_rebuild_every_share(sinL, cosL):
    """``distinct_shares_by_point``: the blocks it keeps are bit for bit those
    of ``shares_by_point``, the others ``factor`` times a kept one to
    round-off, and the repeats are the structural ones (Jones's second lag
    field's ``G`` and ``Lam`` blocks, the second lag row of ``S1``)."""
    from twbgen.aero import operators as ao
    z, w = gauss_points(9.0, 12)
    B = ao._field_basis(None, "legendre", 4, z, 9.0)
    N, nl = B.shape[2], len(aero_wagner.LAGS)
    shapes = ao.operator_shapes(N, nl)
    rng = np.random.default_rng(13)
    c = aero_wagner.coefficients_at_points(w, 1.1, 0.5 + 0.02 * z, np.ones(z.size), -0.2 + 0.01 * z,
                                           rng.uniform(5.0, 6.5, z.size), sinL, cosL)
    for kept in (np.ones(c.shape[0], bool), aero_wagner.SPEED_POWER == 1):
        ck = np.where(kept[:, None], c, 0.0)
        active = np.ones(z.size, bool)
        active[2] = False
        columns, values = aero_wagner.shares_by_point(ck, B, w, active, 1, shapes)
        same, distinct, sources = aero_wagner.distinct_shares_by_point(ck, B, w, active, 1, shapes)
        np.testing.assert_array_equal(same, columns)
        blocks = values.reshape(z.size, -1, N * N)
        kept_blocks = distinct.reshape(z.size, -1, N * N)
        assert len(sources) == blocks.shape[1] and sorted({d for d, _ in sources}) == list(range(kept_blocks.shape[1]))
        for n, (d, factor) in enumerate(sources):
            if factor == 1.0 and [s for s, _ in sources].index(d) == n:
                np.testing.assert_array_equal(kept_blocks[:, d], blocks[:, n])
            np.testing.assert_allclose(factor * kept_blocks[:, d], blocks[:, n], rtol=1e-15,
                                       atol=1e-15 * np.abs(blocks[:, n]).max())
        ratios = sorted({round(f, 12) for _, f in sources} - {1.0})
        assert ratios == [round(0.335 / 0.165, 12), round(0.3 / 0.0455, 12)]
