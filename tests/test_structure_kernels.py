"""Every generated structural kernel against a direct evaluation of the SymPy
expression it was printed from (random inputs)."""
import numpy as np
import pytest
import sympy as sp

from derive import energy, laminate, produce_structure, section, weak_form
from twbgen_generated import structure_assembly, structure_section

RNG = np.random.default_rng(20181)


def _section_args():
    return dict(theta=RNG.uniform(-1.5, 1.5), h=RNG.uniform(0.005, 0.03), l=RNG.uniform(0.2, 0.8),
                d=RNG.uniform(0.05, 0.2), beta=RNG.uniform(-0.7, 0.7), E1=206.8e9, E2=5.17e9,
                G12=3.1e9, G13=2.9e9, G23=2.55e9, nu12=0.25, rho=1528.0)


@pytest.mark.parametrize("layup", ["CAS", "CUS"])
def test_box_section_kernel_equals_sympy(layup):
    for _ in range(2):
        args = _section_args()
        a_ref, inertia_ref = produce_structure.section_numeric(layup, args)
        kernel = getattr(structure_section, "box_section_" + layup.lower())
        a, inertia = kernel(*(args[k] for k in produce_structure.SECTION_ARGS))
        scale = np.abs(np.array(a_ref)).max()
        assert np.allclose(a, a_ref, rtol=1e-10, atol=1e-12 * scale)
        assert np.allclose(inertia, inertia_ref, rtol=1e-10, atol=1e-14)


def test_wall_stiffness_kernel_equals_sympy():
    names, exprs = produce_structure.wall_expressions()
    args = _section_args()
    symbols = sorted(set().union(*(e.free_symbols for e in exprs)), key=str)
    f = sp.lambdify(symbols, list(exprs), "math")
    ref = f(*(args[str(s)] for s in symbols))
    got = structure_section.wall_stiffness(*(args[k] for k in produce_structure.SECTION_ARGS))
    assert np.allclose(got, ref, rtol=1e-11)


def test_rotate_section_kernel_equals_sympy():
    upper, inertia = produce_structure.rotation_expressions()
    a_l = RNG.normal(size=(8, 8))
    a_l = a_l + a_l.T
    inertia_l = RNG.normal(size=len(energy.INERTIA_NAMES))
    beta = 0.43
    values = {sp.Symbol(f"a{i + 1}{j + 1}_l", real=True): a_l[i, j] for i in range(8) for j in range(i, 8)}
    values.update({sp.Symbol(nm + "_l", real=True): inertia_l[k] for k, nm in enumerate(energy.INERTIA_NAMES)})
    values[section.beta] = beta
    a, it = structure_section.rotate_section(a_l, inertia_l, beta)
    ref_upper = [float(e.subs(values)) for e in upper]
    got_upper = [a[i, j] for i in range(8) for j in range(i, 8)]
    assert np.allclose(got_upper, ref_upper, rtol=1e-12, atol=1e-12)
    assert np.allclose(it, [float(e.subs(values)) for e in inertia], rtol=1e-12, atol=1e-12)


def _rotation_entry_by_entry(a_l, inertia_l, beta):
    """``rotate_section`` as its CSE block reads, one assignment per entry
    (the straight evaluation the grouped kernel regroups)."""
    context = produce_structure._rotation_context()
    names = {"np": np, "beta": beta}
    names.update({name: a_l[..., i, j] for name, i, j in context["unpack_a"]})
    names.update({name: inertia_l[..., k] for name, k in context["unpack_inertia"]})
    shape = np.broadcast_shapes(a_l.shape[:-2], inertia_l.shape[:-1], np.shape(beta))
    a, inertia = np.zeros(shape + (8, 8)), np.zeros(shape + (len(energy.INERTIA_NAMES),))
    names.update(a=a, inertia=inertia)
    block = context["block"]
    code = [f"{name} = {expr}" for name, expr in block.temporaries]
    code += [f"{target} = {expr}" for target, expr in zip(context["targets"], block.outputs)]
    exec("\n".join(code), names)
    upper_rows, upper_cols = np.triu_indices(8, 1)
    a[..., upper_cols, upper_rows] = a[..., upper_rows, upper_cols]
    return a, inertia


@pytest.mark.parametrize("shapes", [((144,), (144,)), ((), ()), ((7, 3), (3,)), ((5,), ())])
def test_rotate_section_grouped_equals_entry_by_entry_bit_for_bit(shapes):
    """The grouped evaluation (``produce_structure.grouped_outputs``) does
    every entry's own floating-point operations up to exact rewrites
    (commuted operands, minus signs on the inputs): the same bits, signed
    zeros included (a zero twist, untwisted tables: many exact zeros)."""
    points, twist = shapes
    values = np.array([0.0, -0.0, 1.5, -2.25, 3e-300, -7e5])
    for beta in (np.zeros(twist), RNG.normal(size=twist)):
        a_l = values[RNG.integers(0, len(values), points + (8, 8))] * RNG.uniform(0.5, 2.0, points + (8, 8))
        inertia_l = values[RNG.integers(0, len(values), points + (len(energy.INERTIA_NAMES),))]
        for got, ref in zip(structure_section.rotate_section(a_l, inertia_l, beta),
                            _rotation_entry_by_entry(a_l, inertia_l, beta)):
            assert got.shape == ref.shape and got.flags.c_contiguous
            assert np.array_equal(got.view(np.int64), ref.view(np.int64))


@pytest.mark.parametrize("variant", [v.name for v in weak_form.VARIANTS])
def test_assembly_kernel_equals_term_tables(variant):
    """One quadrature point with random basis values: the kernel's M, G, K
    equal the term tables evaluated by lambdify."""
    v, ops = produce_structure.assembly_expressions(variant)
    nf, N = len(v.fields), 3
    B = RNG.normal(size=(nf, 3, N, 1))
    w = np.array([0.7])
    a = RNG.normal(size=(1, 8, 8))
    a = a + a.transpose(0, 2, 1)
    inertia = RNG.uniform(0.1, 1.0, size=(1, len(energy.INERTIA_NAMES)))
    cf, Omega = np.array([2.3]), 1.7
    M, G, K = getattr(structure_assembly, "assemble_" + variant)(B, w, a, inertia, cf, Omega)
    values = {energy.STIFFNESS[i, j]: a[0, i, j] for i in range(8) for j in range(8)}
    values.update({energy.INERTIA[nm]: inertia[0, k] for k, nm in enumerate(energy.INERTIA_NAMES)})
    values.update({sp.Symbol("cf", real=True): cf[0], sp.Symbol("Omega", real=True): Omega})
    for name, got in (("M", M), ("G", G), ("K", K)):
        ref = np.zeros_like(got)
        for term in ops[name]:
            c = float(sp.lambdify([], term.coeff.subs(values))())
            (fi, di), (fj, dj) = term.test, term.trial
            ref[fi * N:(fi + 1) * N, fj * N:(fj + 1) * N] += w[0] * c * np.outer(B[fi, di, :, 0], B[fj, dj, :, 0])
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-12), name
    assert np.allclose(M, M.T) and np.allclose(K, K.T) and np.allclose(G, -G.T)


@pytest.mark.parametrize("variant", [v.name for v in weak_form.VARIANTS])
def test_uniform_section_path_is_the_array_path(variant):
    """A beam whose points all have one section and one centrifugal stress
    (a uniform beam at rest) takes the coefficients of one section on
    Python floats: bit for bit the coefficients of the arrays, and the
    round-wise sum of the rows' blocks is bit for bit ``np.add.at`` over
    the rows (the former assembly), with varying sections too."""
    nf, N, P = len(structure_assembly.VARIANTS[variant]), 3, 5
    coefficients = getattr(structure_assembly, "coefficients_" + variant)
    terms = structure_assembly.TERMS[variant]
    B = RNG.normal(size=(nf, 3, N, P))
    w = RNG.uniform(0.1, 1.0, P)
    a1 = RNG.normal(size=(8, 8))
    a1 = a1 + a1.T
    inertia1 = RNG.uniform(0.1, 1.0, size=len(energy.INERTIA_NAMES))
    for cf1, Omega in ((0.0, 0.0), (2.3, 1.7)):
        a, inertia, cf = np.repeat(a1[None], P, 0), np.repeat(inertia1[None], P, 0), np.full(P, cf1)
        expected = coefficients(a, inertia, cf, Omega)
        assert np.array_equal(structure_assembly._coefficients(coefficients, a, inertia, cf, Omega), expected)
        assert np.array_equal(coefficients(a1, inertia1, cf1, Omega), expected[:, 0])
    a = a + RNG.normal(size=a.shape) * 1e-3          # varying sections: the arrays' path
    c = structure_assembly._coefficients(coefficients, a, inertia, cf, Omega)
    assert np.array_equal(c, coefficients(a, inertia, cf, Omega))
    blocks = np.matmul(B[terms[:, 1], terms[:, 2]] * (c * w)[:, None, :], B[terms[:, 3], terms[:, 4]].transpose(0, 2, 1))
    former = np.zeros((3, nf, nf, N, N))
    np.add.at(former, (terms[:, 0], terms[:, 1], terms[:, 3]), blocks)
    former = former.transpose(0, 1, 3, 2, 4).reshape(3, nf * N, nf * N)
    for got, ref in zip(structure_assembly.assemble_terms(terms, c, B, w, nf), former):
        assert np.array_equal(got, ref)
