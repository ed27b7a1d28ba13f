"""The prepared aeroelastic model (twbgen.prepared): the same state matrices
as a Case rebuilt at every operating point, built without re-reading anything,
and the generated contract the runtime indexes by."""
import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

import twbgen
from twbgen import blade_files
from twbgen.aeroelastic import build_system
from twbgen.case import Case, case_from_dict, example_path
from twbgen.prepared import AeroelasticModel

TABLE_4_12 = {
    "title": "Table 4-12 CAS wing, indicial",
    "structure": {"kind": "box", "length": 10.0,
                  "box": {"layup": "CAS", "ply_angle_deg": -75.0, "width": 0.757, "height": 0.12,
                          "wall_thickness": 0.03}},
    "aero": {"model": "indicial", "a": -0.3, "lift_slope": "2d"},
    "operating": {"mach": 0.5},
    "solver": {"trial_functions": 9, "modes": 7},
}


def _close(A, B, rtol=1e-9):
    scale = np.abs(B).max()
    assert np.abs(A - B).max() <= rtol * scale, np.abs(A - B).max() / scale


def _eigs(A):
    lam = np.linalg.eigvals(A)
    return lam[np.lexsort((lam.imag, np.round(lam.real, 6)))]


@pytest.mark.parametrize("route", ["modal", "galerkin"])
def test_fixed_wing_speed_affine_equals_rebuilt_case(route):
    """Wagner strips on a fixed wing: A(U) = A0 + s A1 + s^2 A2 reproduces the
    rebuilt case's matrix (a wrong split, e.g. a missing U^2 piece, fails)."""
    case = twbgen.load_case(example_path("table_4_3_cas_m75"))
    model = AeroelasticModel(case, "speed", route=route)
    assert model.affine is not None
    for speed in (20.0, 97.0, 150.0):
        ref = build_system(case.with_overrides({"operating.speed": speed}), route=route)
        got = model.system(speed)
        _close(got.A, ref.A)
        assert got.n_struct == ref.n_struct and np.array_equal(got.speed, ref.speed)


def test_mach_sweep_direct_route_equals_rebuilt_case():
    case = case_from_dict(TABLE_4_12)
    model = AeroelasticModel(case, "mach")
    assert model.affine is None and model.strips is None
    for mach in (0.35, 0.6, 0.8):
        ref = build_system(case.with_overrides({"operating.mach": mach}))
        _close(model.system(mach).A, ref.A)
        assert np.array_equal(model.system_at(mach=mach).A, model.system(mach).A)


def test_rotating_blade_strip_polynomials_equal_rebuilt_case():
    """Per-strip U, U^2 pieces (U_p^2 = inflow^2 + Omega^2 r_p^2) against the
    direct assembly at other rotor speeds and inflows than the prepared one."""
    case = twbgen.load_case(example_path("nrel5mw_flutter"))
    for vary, values in (("omega", (1.5, 2.9)), ("inflow", (0.0, 25.0))):
        gal = AeroelasticModel(case, vary, route="galerkin")
        modal = AeroelasticModel(case, vary)
        assert gal.strips is not None
        for v in values:
            c = case.with_overrides({f"operating.{vary}": v})
            # the Galerkin matrices compare entry by entry; the modal ones by
            # their eigenvalues (mode shapes are defined up to sign)
            _close(gal.system(v).A, build_system(c, route="galerkin").A)
            np.testing.assert_allclose(_eigs(modal.system(v).A), _eigs(build_system(c).A), rtol=1e-8, atol=1e-8)


def test_mixed_model_on_prepared_strips():
    case = twbgen.load_case(example_path("nrel5mw_flutter"), {"aero.model": "mixed"})
    model = AeroelasticModel(case, "omega", route="galerkin")
    assert model.strips is None
    for w in (2.0, 3.4):
        ref = build_system(case.with_overrides({"operating.omega": w}), route="galerkin")
        got = model.system(w)
        _close(got.A, ref.A)
        assert np.array_equal(got.compressible, ref.compressible)


def test_flutter_sweep_reads_nothing_per_point(monkeypatch):
    """A blade sweep built its Case (and read the blade files) at every point
    and refinement step: 53 reads for 41 points.  Now: none during the sweep."""
    case = twbgen.load_case(example_path("nrel5mw_flutter"))
    calls = {"read": 0, "case": 0}
    read, rebuild = blade_files.read, Case.with_overrides

    def counting_read(*a, **k):
        calls["read"] += 1
        return read(*a, **k)

    def counting_rebuild(self, *a, **k):
        calls["case"] += 1
        return rebuild(self, *a, **k)
    monkeypatch.setattr(blade_files, "read", counting_read)
    monkeypatch.setattr(Case, "with_overrides", counting_rebuild)
    r = twbgen.flutter(case, vary="omega", range=(1.5, 3.5), points=21)
    assert r.instability == "flutter" and abs(r.critical - 2.668) < 0.01
    # the API validates the case at the two ends of the range (one build each,
    # which reuses the validated structure: no blade file read again); the
    # sweep's 21 points and its refinement build and read nothing
    assert calls == {"read": 0, "case": 2}


def test_assignment_shortcut_is_the_optimal_assignment():
    from twbgen.flutter import assignment
    rng = np.random.default_rng(3)
    for n in (3, 8, 30):
        for _ in range(20):
            cost = rng.random((n, n))
            if rng.random() < 0.5:          # well separated: row minima distinct
                cost[np.arange(n), rng.permutation(n)] -= 2.0
            cols = assignment(cost)
            best = linear_sum_assignment(cost)[1]
            assert np.isclose(cost[np.arange(n), cols].sum(), cost[np.arange(n), best].sum())
            assert sorted(cols) == list(range(n))


def test_generated_contract_matches_the_derivation_names():
    """The runtime indexes a, inertia and the variants by the generated maps."""
    from twbgen import structure
    from twbgen_generated import structure_assembly as gen
    assert gen.STRAIN_NAMES[gen.STIFFNESS_INDEX["a55"][0]] == "flapwise_bending"
    assert gen.STIFFNESS_INDEX["a56"] == (gen.STRAIN_INDEX["flapwise_bending"], gen.STRAIN_INDEX["twist_rate"])
    assert len(gen.STIFFNESS_INDEX) == 36 and len(gen.STRAIN_NAMES) == 8
    assert structure.INERTIA_NAMES is gen.INERTIA_NAMES and gen.INERTIA_INDEX["warp_ww"] == 12
    assert gen.FIELD_COUNTS == {"all_shear": 6, "all_rigid": 4, "ft_shear": 3, "ft_rigid": 2}
    assert gen.SHEAR["ft_shear"] == (True, False)
    for name, terms in gen.TERMS.items():
        assert terms.shape[1] == 5 and terms[:, 0].max() < len(gen.OPERATORS)
        assert terms[:, [1, 3]].max() < gen.FIELD_COUNTS[name]


def test_section_kernels_on_arrays_equal_pointwise_calls():
    """The generated section functions take all points at once; the array
    result equals the scalar calls point by point."""
    from twbgen_generated import structure_section as gen
    l, d, beta = np.array([0.757, 0.5, 0.3]), np.array([0.1, 0.08, 0.05]), np.array([0.0, 0.2, 0.4])
    mat = (206.8e9, 5.17e9, 3.1e9, 3.1e9, 2.55e9, 0.25, 1528.0)
    for section in (gen.box_section_cas, gen.box_section_cus):
        a, inertia = section(-1.3, 0.03, l, d, beta, *mat)
        assert a.shape == (3, 8, 8) and inertia.shape == (3, len(gen.INERTIA_NAMES))
        for p in range(3):
            ap, ip = section(-1.3, 0.03, l[p], d[p], beta[p], *mat)
            assert np.array_equal(a[p], ap) and np.array_equal(inertia[p], ip)
    ar, ir = gen.rotate_section(a, inertia, beta)
    for p in range(3):
        ap, ip = gen.rotate_section(a[p], inertia[p], beta[p])
        assert np.array_equal(ar[p], ap) and np.array_equal(ir[p], ip)


def test_rotating_modes_stacked_equal_the_generalized_eigenproblem():
    """``_rotating_modes``: one Cholesky reduction and a stacked symmetric
    eigen-solve give the modes of (K0 + Omega^2 dK, M) (scipy's generalized
    solver as the reference), mass-normalised, with signs set against the
    modes at rest (the largest overlap positive), at every rotor speed."""
    import scipy.linalg as sla
    case = twbgen.load_case(example_path("nrel5mw_flutter"))
    model = AeroelasticModel(case, "omega")
    omegas = np.linspace(0.0, 4.0, 9)
    shapes = model._rotating_modes(omegas)
    M, K0, dK = model.at_rest.M, model.at_rest.K, model.spun.K - model.at_rest.K
    m = model.modes
    rest = shapes[0]
    for omega, phi in zip(omegas, shapes):
        K = K0 + omega ** 2 * dK
        w2, ref = sla.eigh(K, M, subset_by_index=[0, m - 1])
        np.testing.assert_allclose(np.diag(phi.T @ K @ phi), w2, rtol=1e-10)
        np.testing.assert_allclose(phi.T @ M @ phi, np.eye(m), atol=1e-10)
        # the same modes as scipy's up to sign
        np.testing.assert_allclose(np.abs(np.diag(ref.T @ M @ phi)), 1.0, rtol=1e-8)
        overlap = rest.T @ M @ phi
        assert np.all(overlap[np.abs(overlap).argmax(axis=0), np.arange(m)] > 0.0)
    # the single-point path is the stacked one
    assert np.array_equal(model._rotating_modes([2.5])[0], model._rotating_modes([1.0, 2.5])[1])


def test_section_mass_equals_the_sections():
    """The centrifugal tension's mass (``section_mass``, tables interpolated
    directly) is the mass of the full sections, for each structure kind."""
    from twbgen import structure as st
    for name in ("nrel5mw_flutter", "table_4_8_blade_m75"):
        case = twbgen.load_case(example_path(name))
        z = np.linspace(0.0, case.structure.length, 57)
        np.testing.assert_array_equal(st.section_mass(case, z),
                                      st.section_properties(case, z)[1][:, st._I["mass"]])


@pytest.mark.parametrize("name, vary, value", [("table_4_3_cas_m75", "speed", 80.0),
                                               ("nrel5mw_flutter", "omega", 2.2),
                                               ("nrel5mw_flutter", "inflow", 12.0)])
@pytest.mark.parametrize("route", ["modal", "galerkin"])
def test_basis_is_the_systems(name, vary, value, route):
    """``basis(value)``, without assembling the system, is the system's basis."""
    model = AeroelasticModel(twbgen.load_case(example_path(name)), vary, route=route)
    system = model.system(value)
    basis = model.basis(value)
    assert np.array_equal(basis, system.basis) and basis.shape[1] == system.n_struct


def _full_lowest(C0, D, omegas, m):
    """The lowest ``m`` eigenpairs of ``C0 + Omega^2 D`` by one full ``eigh`` per point."""
    w2, Y = np.linalg.eigh(C0 + np.asarray(omegas, float)[:, None, None] ** 2 * D)
    return w2[:, :m], Y[:, :, :m]


def _same_values(w2, v, C0, D, omegas):
    """Eigenvalues equal to round-off: a few eps of ``||C0 + Omega^2 D||``
    (the NREL blade's spans 18 to 5e6, so its lowest differ by ~1e-11 relative)."""
    norm = np.abs(np.linalg.eigvalsh(C0 + np.asarray(omegas, float)[:, None, None] ** 2 * D)).max(axis=1)
    assert np.all(np.abs(w2 - v) <= 64 * np.finfo(float).eps * norm[:, None])


def _same_modes(Y, Z, atol=1e-10):
    """Columns of ``Y`` and ``Z`` equal up to sign (unit vectors)."""
    sign = np.sign(np.einsum("kim,kim->km", Y, Z))
    np.testing.assert_allclose(Y * sign[:, None, :], Z, atol=atol)


def _spd(rng, n):
    X = rng.standard_normal((n, n))
    return X @ X.T + n * np.eye(n)


def test_field_groups_of_the_blades():
    """The NREL 5-MW blade's v0 and phi are uncoupled in M, K0 and dK (only
    G couples them): two groups, one block solve; the Table 4-8 blade's six
    fields are coupled through K0: one group, the full solve."""
    nrel = AeroelasticModel(twbgen.load_case(example_path("nrel5mw_flutter")), "omega")
    nrel._rotating_modes([1.0])
    blocks = nrel._standard[-1]
    N = nrel.N
    assert blocks is not None and len(blocks.batches) == 1
    ids, rows = blocks.batches[0][:2]
    assert ids == [0, 1] and np.array_equal(rows, np.arange(2 * N).reshape(2, N))
    blade = AeroelasticModel(twbgen.load_case(example_path("table_4_8_blade_m75")), "omega")
    blade._rotating_modes([1.0])
    assert blade._standard[-1] is None


def test_block_solve_of_the_nrel_blade_equals_the_full_solve():
    """``_rotating_modes`` by field blocks: the same eigenvalues and modes
    (signs included: each set against the modes at rest) as one full
    ``eigh`` of the 24 x 24 ``C0 + Omega^2 D`` per rotor speed, to round-off;
    the reference modes those of the full ``eigh(C0)``."""
    model = AeroelasticModel(twbgen.load_case(example_path("nrel5mw_flutter")), "omega")
    omegas = np.linspace(0.0, 4.0, 17)
    w2, shapes = model._rotating_modes(omegas, with_values=True)
    LinvT, C0, D, reference, m, blocks = model._standard
    assert blocks is not None
    v, Z = _full_lowest(C0, D, omegas, m)
    _same_values(w2, v, C0, D, omegas)
    _same_modes(np.linalg.solve(LinvT, shapes), Z)
    _same_modes(reference[None], _full_lowest(C0, D, [0.0], m)[1])
    # the sign convention: each mode's largest overlap with the reference positive
    overlap = np.matmul(reference.T, np.linalg.solve(LinvT, shapes))
    assert np.all(np.take_along_axis(overlap, np.abs(overlap).argmax(axis=1)[:, None, :], 1) > 0.0)
    assert np.array_equal(model._rotating_modes(omegas)[3], model._rotating_modes(omegas[3:4])[0])


def test_block_solve_of_a_synthetic_blade_equals_the_full_solve():
    """Three fields, the first and the third coupled and the second alone
    (groups of unequal sizes, one group's rows not contiguous): the merged
    block solve equals the full ``eigh``; identical blocks (every eigenvalue
    a tie between groups) are merged in field order, the first group's mode
    first."""
    from twbgen.prepared import _field_groups, _FieldBlocks
    rng = np.random.default_rng(7)
    N, m = 4, 7
    C0, D = np.zeros((3 * N, 3 * N)), np.zeros((3 * N, 3 * N))
    outer, inner = np.r_[0:N, 2 * N:3 * N], np.r_[N:2 * N]
    for X in (C0, D):
        X[np.ix_(outer, outer)] = _spd(rng, 2 * N)
        X[np.ix_(inner, inner)] = _spd(rng, N)
    groups = _field_groups(C0, D, 3, N)
    assert [g.tolist() for g in groups] == [outer.tolist(), inner.tolist()]
    omegas = np.linspace(0.0, 3.0, 7)
    blocks = _FieldBlocks(groups, C0, D, m)
    w2, Y = blocks.eigh(blocks.matrices(omegas ** 2))
    v, Z = _full_lowest(C0, D, omegas, m)
    _same_values(w2, v, C0, D, omegas)
    _same_modes(Y, Z)
    # ties: two identical uncoupled fields
    block = _spd(rng, N)
    C0, D = np.kron(np.eye(2), block), np.kron(np.eye(2), 0.1 * block)
    blocks = _FieldBlocks(_field_groups(C0, D, 2, N), C0, D, 2 * N)
    w2, Y = blocks.eigh(blocks.matrices(np.ones(1)))
    assert np.array_equal(w2[0, 0::2], w2[0, 1::2])
    assert np.all(Y[0, N:, 0::2] == 0.0) and np.all(Y[0, :N, 1::2] == 0.0)


def test_coupled_fields_fall_back_to_the_full_solve():
    """One entry coupling the NREL blade's v0 and phi (in K0, so in C0 and
    D) makes one group: ``_rotating_modes`` is then the full ``eigh`` of
    ``C0 + Omega^2 D``, bit for bit, the signs set against the reference
    modes.  The groups are the coupling graph's connected components:
    two coupled pairs of fields are two groups, one entry joining them (in
    one triangle only) makes one."""
    import dataclasses
    from twbgen.prepared import _field_groups
    model = AeroelasticModel(twbgen.load_case(example_path("nrel5mw_flutter")), "omega")
    K = model.at_rest.K.copy()
    N = model.N
    K[0, N] = K[N, 0] = 1e-9 * K[0, 0]
    model.at_rest = dataclasses.replace(model.at_rest, K=K)
    omegas = np.linspace(0.5, 3.5, 5)
    w2, shapes = model._rotating_modes(omegas, with_values=True)
    LinvT, C0, D, reference, m, blocks = model._standard
    assert blocks is None
    v, Z = _full_lowest(C0, D, omegas, m)
    Z = Z * np.sign(np.take_along_axis(reference.T @ Z, np.abs(reference.T @ Z).argmax(axis=1)[:, None, :], 1))
    assert np.array_equal(w2, v) and np.array_equal(shapes, np.matmul(LinvT, Z))
    chain = np.eye(4 * 3)
    chain[2, 3] = chain[3, 2] = chain[7, 10] = chain[10, 7] = 0.5    # fields 0-1 and 2-3
    assert [g.tolist() for g in _field_groups(chain, np.eye(12), 4, 3)] == [list(range(6)), list(range(6, 12))]
    chain[6, 5] = 0.5                                                # and 2-1, in one triangle only
    assert [g.tolist() for g in _field_groups(chain, np.eye(12), 4, 3)] == [list(range(12))]


@pytest.mark.parametrize("name, vary, values", [("table_4_3_cas_m75", "speed", [80.0, 95.0]),
                                                ("table_4_12_cas_m75", "mach", [0.4, 0.5]),
                                                ("nrel5mw_flutter", "omega", [2.2, 1.5, 3.0]),
                                                ("nrel5mw_flutter", "inflow", [12.0, 4.0]),
                                                ("table_4_8_blade_m75", "omega", [1.0, 6.0])])
@pytest.mark.parametrize("route", ["modal", "galerkin"])
def test_first_basis_of_the_states_is_a_fresh_solve(name, vary, values, route):
    """The basis that :meth:`states_and_first_basis` takes from the grid's
    evaluation (a rotor-speed sweep: the first of its stacked modes) is
    :meth:`basis` at the first value, solved alone, bit for bit, and its
    matrices are :meth:`state_matrices`'."""
    case = twbgen.load_case(example_path(name))
    model = AeroelasticModel(case, vary, route=route)
    A, basis = model.states_and_first_basis(values)
    assert np.array_equal(basis, AeroelasticModel(case, vary, route=route).basis(values[0]))
    assert np.array_equal(A, model.state_matrices(values))


def test_rotating_modes_on_a_singular_mass_matrix_is_a_numerical_error():
    """A mass matrix that is not positive definite stops with NumericalError
    (and the conditioning hint), not a LAPACK traceback."""
    import dataclasses
    from twbgen.errors import NumericalError
    model = AeroelasticModel(twbgen.load_case(example_path("nrel5mw_flutter")), "omega")
    M = model.at_rest.M.copy()
    M[0, :] = M[:, 0] = 0.0
    model.at_rest = dataclasses.replace(model.at_rest, M=M)
    with pytest.raises(NumericalError, match="not positive definite"):
        model._rotating_modes([2.0])


@pytest.mark.parametrize("name, vary", [("table_4_3_cas_m75", "speed"), ("nrel5mw_flutter", "omega"),
                                        ("nrel5mw_flutter", "inflow")])
def test_state_size_is_the_matrices(name, vary):
    model = AeroelasticModel(twbgen.load_case(example_path(name)), vary)
    values = {"speed": [40.0, 90.0], "omega": [1.0, 2.0], "inflow": [5.0, 9.0]}[vary]
    assert model.state_size() == model.state_matrices(values).shape[1]
    assert AeroelasticModel(case_from_dict(TABLE_4_12), "mach").state_size() is None



@pytest.mark.parametrize("name", ["nrel5mw_flutter", "table_4_8_blade_m75"])
def test_strip_sums_in_reused_workspaces_equal_fresh_ones(name):
    """The sums in a model's reused buffers and bound views (per number of
    points, :meth:`AeroelasticModel._sums_workspace`; fewer points in the
    leading rows of a larger one's) equal those in new arrays bit for bit,
    whatever was summed in them before; and the states
    of a grid, of single points between grids and of a grid again are the
    same."""
    case = twbgen.load_case(example_path(name))
    model = AeroelasticModel(case, "omega")
    pieces = model.strips
    omegas = np.linspace(1.0, 12.0, 41)
    inflows = np.linspace(0.0, 30.0, 41)
    U = np.sqrt(inflows[:, None] ** 2 + (omegas[:, None] * (case.operating.hub_radius + model.z)) ** 2)
    for k in (41, 1, 3, 41, 1):
        fresh = model._strip_sums(pieces, omegas[:k], inflows[:k], U[:k])
        reused = model._strip_sums(pieces, omegas[:k], inflows[:k], U[:k], model._sums_workspace(pieces, k))
        assert np.array_equal(fresh, reused)
    # fewer points than a kept workspace: its leading rows, no new buffers
    assert np.shares_memory(model._sums_workspace(pieces, 1)[0], model._sums_workspace(pieces, 41)[0])
    values = np.linspace(1.0, 12.0, 41)
    grid = model.state_matrices(values)
    single = model.state_matrices(values[7:8])
    assert np.array_equal(model.state_matrices(values), grid)
    assert np.array_equal(model.state_matrices(values[7:8]), single)


def _full_strip_sums(model, omegas, inflows, U):
    """The strip sums with every U-linear block of ``T1`` (no repeats
    folded): ``T0 + inflow^2 T2 + Omega^2 T2r + U @ T1`` added block by
    block, ``T1`` from ``aero_wagner.shares_by_point``."""
    import math
    from twbgen.aero import operators as aero_ops
    from twbgen_generated import aero_wagner
    P, N, aero = model.z.size, model.N, model.case.aero
    c = aero_wagner.coefficients_at_points(model.w, aero.density, model.b_q, np.ones(P), model.a_q,
                                           model._wagner_lift_slopes(), math.sin(model.sweep), math.cos(model.sweep))
    c = np.where((aero_wagner.SPEED_POWER == 1)[:, None], c, 0.0)
    B = aero_ops._field_basis(model.B_aero, model.basis_kind, N, model.z, model.length)
    used, T1 = aero_wagner.shares_by_point(c, B, model.w, np.ones(P, bool), 0, model.strips["shapes"])
    flat = np.tile(model.strips["T0"], (len(omegas), 1))
    for sl, T2, T2r in model.strips["square"]:
        flat[:, sl] += inflows[:, None] ** 2 * T2 + omegas[:, None] ** 2 * T2r
    flat[:, used] += U @ T1
    return flat


@pytest.mark.parametrize("name, N", [("nrel5mw_flutter", 12), ("table_4_8_blade_m75", 9)])
def test_strip_sums_fold_the_repeated_lag_field_blocks(name, N):
    """The rotating blade's U-linear strip pieces hold 8 of the 12 blocks:
    Jones's second lag field's ``G`` blocks are 0.335/0.165 times the
    first's, its ``Lam`` block 0.3/0.0455 times the first's, ``S1``'s second
    lag row the first's (found in the term tables, not in the numbers);
    the sums with them folded in equal the full ``U @ T1`` to round-off."""
    case = twbgen.load_case(example_path(name))
    model = AeroelasticModel(case, "omega")
    pieces = model.strips
    assert model.N == N and pieces["T1"].shape == (model.z.size, 8 * N * N)
    G, Lam = 0.335 / 0.165, 0.3 / 0.0455
    expected = [(0, 1.0), (1, 1.0), (2, 1.0), (3, 1.0), (4, 1.0), (4, G), (5, 1.0), (5, G),
                (6, 1.0), (6, 1.0), (7, 1.0), (7, Lam)]
    assert [b[0] for b in pieces["blocks"]] == ["Ca"] * 4 + ["G"] * 4 + ["S1"] * 2 + ["Lam"] * 2
    assert [d for d, _ in pieces["sources"]] == [d for d, _ in expected]
    np.testing.assert_allclose([f for _, f in pieces["sources"]], [f for _, f in expected], rtol=1e-15)
    omegas = np.linspace(1.0, 12.0, 41)
    inflows = np.linspace(0.0, 30.0, 41)
    U = np.sqrt(inflows[:, None] ** 2 + (omegas[:, None] * (case.operating.hub_radius + model.z)) ** 2)
    full = _full_strip_sums(model, omegas, inflows, U)
    for k in (41, 1):
        got = model._strip_sums(pieces, omegas[:k], inflows[:k], U[:k], model._sums_workspace(pieces, k))
        assert np.abs(got - full[:k]).max() <= 1e-14 * np.abs(full[:k]).max()


@pytest.mark.parametrize("name, route", [("table_4_3_cas_m75", "modal"), ("table_4_3_cas_m75", "galerkin"),
                                         ("table_4_12_cas_m75", "modal"), ("barmby_40a", "galerkin")])
def test_speed_affine_solve_is_numpys_bit_for_bit(name, route, monkeypatch):
    """The speed-affine split's in-place ``dgesv`` (:func:`_solve_in_place`)
    gives ``numpy.linalg.solve``'s solution of the same pencil, to the bit."""
    import twbgen.prepared as prep
    seen = []
    original = prep._solve_in_place

    def recorded(lhs, rhs):
        expected = np.linalg.solve(np.array(lhs), np.array(rhs))
        got = original(lhs, rhs)
        seen.append(got.tobytes() == np.ascontiguousarray(expected).tobytes())
        return got

    monkeypatch.setattr(prep, "_solve_in_place", recorded)
    case = twbgen.load_case(example_path(name)).with_overrides({"aero.model": "wagner"})
    assert prep.AeroelasticModel(case, "speed", route).affine is not None
    assert seen == [True]


def test_solve_in_place_singular_raises_as_numpy():
    import twbgen.prepared as prep
    with pytest.raises(np.linalg.LinAlgError):
        prep._solve_in_place(np.zeros((3, 3), order="F"), np.ones((3, 2), order="F"))


def test_bench_counts_the_modal_solves_the_model_makes():
    """``bench/runtime.py`` counts a rotating blade's modal-basis solves as
    bare eigen-solves: its matrices (``_modal_matrices``) must be the ones
    the model solves, the whole ``C(Omega)`` or its uncoupled groups'
    blocks; their eigenvalues, merged, are the model's ``omega^2`` at every
    grid point: bit for bit by the model's solver (:mod:`twbgen.small_eigh`),
    to round-off by LAPACK's ``eigh``, which the bench times."""
    import importlib
    import pathlib
    import sys
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench"))
    try:
        runtime = importlib.import_module("runtime")
    finally:
        sys.path.pop(0)
    fl = importlib.import_module("twbgen.flutter")
    case = twbgen.load_case(example_path("nrel5mw_flutter"))
    values = np.linspace(1.5, 3.5, 7)
    stacks = runtime._modal_matrices(fl, case, "omega", (1.5, 3.5), 7)
    model = AeroelasticModel(case, "omega", "modal", None)
    w2, _ = model._rotating_modes(values, with_values=True)
    blocks = model._standard.blocks
    assert (blocks is None) == (len(stacks) == 1 and stacks[0].ndim == 3)
    from twbgen import small_eigh
    for solver in (small_eigh.eigh, np.linalg.eigh):
        solved = np.concatenate([solver(C)[0].reshape(len(values), -1) for C in stacks], axis=1)
        merged = np.sort(solved, axis=1)[:, :w2.shape[1]]
        if solver is small_eigh.eigh:
            np.testing.assert_array_equal(merged, w2)       # the same calls
        else:
            norm = np.abs(solved).max(axis=1, keepdims=True)
            assert np.all(np.abs(merged - w2) <= 64 * np.finfo(float).eps * norm)
    assert runtime._modal_matrices(fl, twbgen.load_case(example_path("table_4_3_cas_m75")),
                                   "speed", (20.0, 150.0), 5) is None
