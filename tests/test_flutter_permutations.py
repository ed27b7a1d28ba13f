"""The batched tracking's branch permutations (:func:`twbgen.flutter._track_grid`:
stacked solves, :func:`_screened_assignments` (single-precision products) with
:func:`track` for the undecided steps), every branch, on the sweeps of
``bench/runtime.py``: the same as with the former costs (full MAC quotient,
``np.partition`` margin test, kept here as the reference) and, where no
eigenvalues are repeated, as point-by-point tracking with
:func:`twbgen.flutter.track`.

The Table 4-12 Mach sweep has exactly repeated lag eigenvalues (triples,
``-3.893`` at Mach 0.32): between those any choice is a tie that the
products' round-off decides (batched products against one product per
step), so its lag branches differ from point-by-point tracking; its
structural branches do not (``test_flutter_batched``)."""
import importlib
import pathlib
import sys

import numpy as np
import pytest

import twbgen
from twbgen.case import example_path

fl = importlib.import_module("twbgen.flutter")


# The double-precision references of the screen (formerly the batched
# tracking's own costs and margin test, now test oracles).
def _step_costs(prev_lam, lam, prod):
    """Tracking costs ``cost[j, r, c]`` of every step from the double
    products (:func:`_step_products`): ``1 - |prod|^2`` plus ``0.1 |delta
    lambda| / max(1, |lambda|max)``, :func:`track`'s to ~1e-15 (unit
    eigenvectors: the MAC's denominator is 1 to a few ulp)."""
    cost = np.subtract(prev_lam.real[:, :, None], lam.real[:, None, :])
    np.multiply(cost, cost, out=cost)
    part = np.subtract(prev_lam.imag[:, :, None], lam.imag[:, None, :])
    np.multiply(part, part, out=part)
    cost += part
    np.sqrt(cost, out=cost)                                     # |delta lambda|
    cost *= fl._distance_weight(prev_lam)[:, None, None]
    cost += 1.0
    np.multiply(prod.real, prod.real, out=part)                 # - MAC
    cost -= part
    np.multiply(prod.imag, prod.imag, out=part)
    cost -= part
    return cost


def _assignments(cost):
    """:func:`assignment` of every step ``cost[j]`` where it is certain: the
    row minima are distinct columns and each is cheaper than the row's next
    column by more than ``TIE_MARGIN``; ``-1`` rows elsewhere (counted: one
    entry per row within the margin of its minimum)."""
    cols = np.argmin(cost, axis=2)
    ordered = np.sort(cols, axis=1)
    ok = (ordered[:, 1:] != ordered[:, :-1]).all(axis=1)
    if cost.shape[2] > 1 and ok.any():
        sub, sub_cols = (cost, cols) if ok.all() else (cost[ok], cols[ok])
        near = np.subtract(sub, np.take_along_axis(sub, sub_cols[:, :, None], axis=2)) <= fl.TIE_MARGIN
        ok[ok] = near.reshape(near.shape[0], -1).sum(axis=1) == cost.shape[1]
    cols[~ok] = -1
    return cols


def _table_4_12_wing():
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench"))
    try:
        from run import table_4_12_wing
    finally:
        sys.path.pop(0)
    return table_4_12_wing()


BENCH_SWEEPS = [
    (lambda: twbgen.load_case(example_path("table_4_3_cas_m75")), "speed", (20.0, 150.0), 53),
    (_table_4_12_wing, "mach", (0.3, 0.85), 200),
    (lambda: twbgen.load_case(example_path("nrel5mw_flutter")), "omega", (1.5, 3.5), 41),
]


def _permutations_point_by_point(sweep, values):
    """``perm[j][b]``: the raw eigenvalue of point j that :func:`track`
    chooses, step by step, to continue branch b."""
    lam, vec = sweep.eigenpairs(values[0])
    raws, perm = [lam], [np.arange(lam.size)]
    for v in values[1:]:
        lam1, vec1 = sweep.eigenpairs(v)
        cols = fl.branch_assignment(lam[perm[-1]], lam1, fl._track_cost(lam[perm[-1]], vec[:, perm[-1]], lam1, vec1))
        perm.append(cols)
        raws.append(lam1)
        lam, vec = lam1, vec1
    return np.array(raws), np.array(perm)


def _former_track_costs(lam0, vec0, lam, vec):
    """The batched costs before the MAC denominator was dropped."""
    prev_vec = np.conj(np.concatenate([vec0[None], vec[:-1]]))
    prod = np.matmul(prev_vec.transpose(0, 2, 1), vec)
    prev_lam = np.concatenate([lam0[None], lam[:-1]])
    num = prod.real ** 2 + prod.imag ** 2

    def sq(v):
        return np.sum(v.real ** 2 + v.imag ** 2, 1)
    den = sq(prev_vec)[:, :, None] * sq(vec)[:, None, :]
    mac = num / np.maximum(den, np.finfo(float).tiny)
    scale = np.maximum(1.0, np.abs(prev_lam).max(axis=1))
    d = prev_lam[:, :, None] - lam[:, None, :]
    dist = np.sqrt(d.real ** 2 + d.imag ** 2)
    return (1.0 - mac) + (0.1 / scale)[:, None, None] * dist, prod


def _former_assignments(cost):
    """:func:`_assignments` with the former margin test (``np.partition``)."""
    cols = np.argmin(cost, axis=2)
    ok = np.all(np.diff(np.sort(cols, axis=1), axis=1) != 0, axis=1)
    if cost.shape[2] > 1 and ok.any():
        two = np.partition(cost[ok], 1, axis=2)
        ok[ok] = np.all(two[:, :, 1] - two[:, :, 0] > fl.TIE_MARGIN, axis=1)
    cols[~ok] = -1
    return cols


@pytest.fixture(scope="module", params=range(len(BENCH_SWEEPS)), ids=["table_4_3", "table_4_12", "nrel5mw"])
def bench_grid(request):
    make, vary, rng, points = BENCH_SWEEPS[request.param]
    sweep = fl._Sweep(make(), vary, "modal", None)
    values = np.linspace(*rng, points)
    return request.param, sweep, values, fl._track_grid(sweep, values, omega_ref=1.0)


def test_permutations_equal_former_costs(bench_grid, monkeypatch):
    _, sweep, values, (raw, perm, _) = bench_grid
    steps = {}
    step_products = fl._step_products

    def products(lam0, vec0, lam, vec, dtype=complex):       # the vectors kept for the former costs
        steps["last"] = (lam0, vec0, lam, vec)
        return step_products(lam0, vec0, lam, vec, dtype)

    def former_batched(prev_lam, lam, prod):
        return _former_assignments(_former_track_costs(*steps["last"])[0])
    monkeypatch.setattr(fl, "_step_products", products)
    # the former batched costs and margin test instead of the screen
    monkeypatch.setattr(fl, "_screened_assignments", former_batched)
    raw_ref, perm_ref, _ = fl._track_grid(sweep, values, omega_ref=1.0)
    assert np.array_equal(raw, raw_ref)
    assert np.array_equal(perm, perm_ref)


def test_permutations_equal_point_by_point(bench_grid):
    index, sweep, values, (raw, perm, _) = bench_grid
    if index == 1:
        pytest.skip("repeated lag eigenvalues: ties decided by round-off (module docstring)")
    raw_ref, perm_ref = _permutations_point_by_point(sweep, values)
    if sweep.model.strips is not None:
        # rotating strips: one point's matrix equals the stacked one to
        # round-off (test_flutter_batched), so LAPACK may list the
        # eigenvalues in another order; every branch must still follow the
        # same eigenvalues
        tracked = np.take_along_axis(raw, perm, axis=1)
        tracked_ref = np.take_along_axis(raw_ref, perm_ref, axis=1)
        np.testing.assert_allclose(tracked, tracked_ref, rtol=0, atol=1e-11 * np.abs(raw_ref).max())
    else:
        assert np.array_equal(raw, raw_ref)
        assert np.array_equal(perm, perm_ref)


def _grid_steps(sweep, values):
    """The grid's eigenpairs ``lam, vec`` and its steps' ``prev_lam, prod``
    (:func:`_step_products`)."""
    lam, vec = sweep.solve(sweep.matrices(values), values)
    return (lam, vec) + fl._step_products(lam[0], vec[0], lam[1:], vec[1:])


def test_margin_test_equals_partition():
    """The counting margin test of :func:`_assignments` (the screen's double
    reference) decides as the former partition one, also at and around
    ``TIE_MARGIN``."""
    case = twbgen.load_case(example_path("table_4_3_cas_m75"))
    sweep = fl._Sweep(case, "speed", "modal", None)
    values = np.linspace(20.0, 150.0, 27)
    lam, vec, prev_lam, prod = _grid_steps(sweep, values)
    cost = _step_costs(prev_lam, lam[1:], prod)
    rng = np.random.default_rng(1)
    for _ in range(200):
        c = cost.copy()
        j, r = rng.integers(c.shape[0]), rng.integers(c.shape[1])
        other = rng.integers(c.shape[2])
        c[j, r, other] = c[j, r].min() + rng.choice([0.0, 0.5, 1.0, 2.0, 10.0]) * fl.TIE_MARGIN
        assert np.array_equal(_assignments(c.copy()), _former_assignments(c.copy()))


def test_screen_decides_as_the_double_costs(bench_grid):
    """:func:`_screened_assignments` (single-precision products) decides a
    step only where :func:`_assignments` on the double costs chooses the
    same columns: on the bench grids (it decides most steps there, except
    the Table 4-12 wing's, whose repeated lag eigenvalues no margin
    separates), and where a second column's product is made that of the
    best one times ``1 - d``, with d from 0 to well above the screen's
    margin."""
    index, sweep, values, _ = bench_grid
    lam, vec, prev_lam, prod = _grid_steps(sweep, values[:40])
    screen = fl._step_products(lam[0], vec[0], lam[1:], vec[1:], dtype=np.complex64)[1]

    def check(p, p32):
        got = fl._screened_assignments(prev_lam, lam[1:], p32)
        expected = _assignments(_step_costs(prev_lam, lam[1:], p))
        decided = got[:, 0] >= 0
        assert np.array_equal(got[decided], expected[decided])
        return decided
    decided = check(prod, screen)
    if index != 1:
        assert decided.mean() > 0.5
    rng = np.random.default_rng(3)
    margin = fl.SCREEN_MARGIN_PER_STATE * prod.shape[1]
    for _ in range(100):
        p = prod.copy()
        j, r = rng.integers(p.shape[0]), rng.integers(p.shape[1])
        best = int(np.argmax(np.abs(p[j, r])))
        other = int(rng.integers(p.shape[2]))
        if other == best:
            continue
        p[j, r, other] = p[j, r, best] * (1.0 - rng.choice([0.0, 1e-13, 0.1, 0.5, 1.0, 2.0, 10.0]) * margin)
        check(p, p.astype(np.complex64))


def test_costs_are_track_costs_to_round_off():
    """:func:`_step_costs` drops the MAC denominator (unit eigenvectors):
    its costs equal :func:`_track_cost`'s far below ``TIE_MARGIN``."""
    case = twbgen.load_case(example_path("nrel5mw_flutter"))
    sweep = fl._Sweep(case, "omega", "modal", None)
    values = np.linspace(1.5, 3.5, 9)
    lam, vec, prev_lam, prod = _grid_steps(sweep, values)
    cost = _step_costs(prev_lam, lam[1:], prod)
    for j in range(values.size - 1):
        expected = fl._track_cost(lam[j], vec[j], lam[j + 1], vec[j + 1])
        assert np.abs(cost[j] - expected).max() < 1e-2 * fl.TIE_MARGIN
        assert np.allclose(prod[j], np.conj(vec[j]).T @ vec[j + 1], rtol=0.0, atol=1e-14)



def _splitting_pair(p):
    """``[[-1, 1], [p, -1]]``: eigenvalues ``-1 +- sqrt(p)``, a complex pair
    for ``p < 0`` that turns into two real roots for ``p > 0``; the
    eigenvectors ``[1, +-sqrt(p)]`` (unit), conjugate for ``p < 0``."""
    A = np.array([[-1.0, 1.0], [p, -1.0]])
    lam, vec = np.linalg.eig(A)
    lam, vec = lam.astype(complex), vec.astype(complex)
    return lam, vec / np.sqrt(np.sum(np.abs(vec) ** 2, axis=0))


@pytest.mark.parametrize("rows", [(0, 1), (1, 0)])
@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_pair_split_tie_is_decided_one_way(rows, order):
    """Where a complex pair becomes two real roots, both ways of continuing
    the pair cost exactly the same; the member with Im > 0 continues by the
    larger real root, whatever the order of the branches and LAPACK's
    order of the roots."""
    lam0, vec0 = _splitting_pair(-0.01)
    lam0, vec0 = lam0[list(rows)], vec0[:, list(rows)]
    lam1, vec1 = _splitting_pair(0.01)
    cols = list(order)
    lam1, vec1 = lam1[cols], vec1[:, cols]
    cost = fl._track_cost(lam0, vec0, lam1, vec1)
    np.testing.assert_array_equal(cost[0], cost[1])           # the exact tie
    tracked, _ = fl.track(lam0, vec0, lam1, vec1)
    upper = int(np.argmax(lam0.imag))
    assert tracked[upper] == pytest.approx(-0.9) and tracked[1 - upper] == pytest.approx(-1.1)


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_real_roots_joining_a_pair_keep_the_split_order(order):
    """The reverse step: the larger real root continues by the member with
    Im > 0, so a pair that splits and joins again is tracked back onto
    itself."""
    lam0, vec0 = _splitting_pair(0.01)
    lam1, vec1 = _splitting_pair(-0.01)
    cols = list(order)
    lam1, vec1 = lam1[cols], vec1[:, cols]
    tracked, tracked_vec = fl.track(lam0, vec0, lam1, vec1)
    larger = int(np.argmax(lam0.real))
    assert tracked[larger].imag > 0.0 and tracked[1 - larger].imag < 0.0
    lam2, vec2 = _splitting_pair(0.01)
    back, _ = fl.track(tracked, tracked_vec, lam2, vec2)
    np.testing.assert_array_equal(back, lam0)


def test_pair_rule_leaves_costs_that_are_not_tied():
    """The rule only chooses among optimal assignments: where the costs
    differ (a branch is nearer one root) the assignment stands."""
    prev = np.array([-1.0 + 0.1j, -1.0 - 0.1j])
    lam = np.array([-1.1 + 0.0j, -0.9 + 0.0j])
    cost = np.array([[0.1, 0.2], [0.35, 0.4]])      # the mirror image (swapped columns) costs 0.55, not 0.5
    cols = fl.branch_assignment(prev, lam, cost)
    np.testing.assert_array_equal(cols, fl.assignment(cost))
    tied = np.array([[0.1, 0.1], [0.1, 0.1]])
    np.testing.assert_array_equal(lam[fl.branch_assignment(prev, lam, tied)], [-0.9, -1.1])


@pytest.mark.parametrize("rows", [(0, 1, 2), (2, 1, 0)])
@pytest.mark.parametrize("order", [(0, 1, 2), (1, 2, 0)])
def test_pair_turning_into_a_real_root_and_another_pairs_member(rows, order):
    """The Table 4-8 blade's 1F pair at 6.9 rad/s (31 points over 1-60 rad/s):
    both members want the same real root, and whichever takes it leaves the
    other the nearer member of another pair; the assignment and its mirror
    image cost the same.  The member with Im > 0 takes the real root
    (larger (Im, Re) than the other pair's member with Im < 0), whatever
    the orders.  Costs symmetric under conjugation, as a real matrix's are."""
    a = -5.0 + 9.8j                                     # a pair member
    prev = np.array([a, np.conj(a), -30.0 + 0j])
    r, c = -4.0 + 0j, 12.4 + 19.8j
    lam = np.array([r, c, np.conj(c)])
    cost = np.array([[0.1, 0.3, 0.2],                   # a: r, then conj(c)
                     [0.1, 0.2, 0.3],                   # conj(a): r, then c (the mirror of a's row)
                     [2.0, 0.9, 0.9]])                  # the real row: c and conj(c) alike
    prev, cost = prev[list(rows)], cost[list(rows)]
    lam, cost = lam[list(order)], cost[:, list(order)]
    cols = fl.branch_assignment(prev, lam, cost)
    assert lam[cols[list(prev).index(a)]] == r
    assert cost[np.arange(3), cols].sum() == pytest.approx(1.2)


def _partner_cases():
    """Eigenvalue sets: conjugate pairs and real roots (an involution), a
    repeated real root, a complex value without its conjugate and a
    repeated pair (no involution)."""
    pair = [1.0 + 2.0j, 1.0 - 2.0j]
    return [np.array(pair + [-0.5, -3.0 + 1.0j, -3.0 - 1.0j, 0.0]),
            np.array(pair + [-0.5, -0.5, 2.0]),
            np.array(pair + [4.0 + 1.0j, -0.5, 2.0]),
            np.array(pair + pair + [-0.5])]


def _brute_force_partners(values):
    """Each value's exact conjugate by search, ``None`` unless every complex
    value has exactly one and the pairing is an involution."""
    partner = []
    for k, v in enumerate(values.tolist()):
        if v.imag == 0.0:
            partner.append(k)
            continue
        matches = [j for j, u in enumerate(values.tolist()) if u == v.conjugate()]
        if not matches:
            return None
        partner.append(matches[0])
    partner = np.array(partner)
    return partner if np.array_equal(partner[partner], np.arange(values.size)) else None


@pytest.mark.parametrize("values", _partner_cases())
def test_stacked_partners_are_the_per_set_ones_in_any_order(values):
    """The partners computed once per point (:func:`_stacked_conjugate_partners`)
    and carried to the branches' order (:func:`_permuted_partners`) equal
    :func:`_conjugate_partners` of the permuted values, ``None`` included."""
    rng = np.random.default_rng(7)
    stacked = fl._stacked_conjugate_partners(np.stack([values, values[::-1]]))
    for row, vals in zip(stacked, (values, values[::-1])):
        for _ in range(6):
            order = rng.permutation(vals.size)
            expected = _brute_force_partners(vals[order])
            assert (fl._conjugate_partners(vals[order]) is None) == (expected is None)
            got = fl._permuted_partners(row, order)
            if expected is None:
                assert got is None
            else:
                np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("name, vary, rng, points", [
    ("table_4_3_cas_m75", "speed", (20.0, 150.0), 53),
    ("table_4_8_blade_m75", "omega", (1.0, 12.0), 41),
    ("nrel5mw_flutter", "omega", (1.5, 3.5), 41)])
def test_grid_partners_equal_the_per_step_ones(name, vary, rng, points, monkeypatch):
    """The tracking's undecided steps get the conjugate partners of their
    rows and columns from one computation per point; they are those of
    :func:`_conjugate_partners` on the step's own rows and columns."""
    steps = []
    original = fl.branch_assignment

    def checked(prev_lam, lam, cost, mirrors=None):
        assert mirrors is not None
        for got, values in zip(mirrors, (prev_lam, lam)):
            expected = _brute_force_partners(values)
            assert (got is None) == (expected is None)
            if expected is not None:
                np.testing.assert_array_equal(got, expected)
        steps.append(1)
        return original(prev_lam, lam, cost, mirrors)

    monkeypatch.setattr(fl, "branch_assignment", checked)
    twbgen.flutter(twbgen.load_case(example_path(name)), vary, rng, points)
    assert steps


def _per_step_cost(prev_lam, prev_vec, lam, vec, prod):
    """The per-step cost as :func:`track` computed it before the stacked
    costs: ``1 - MAC`` (:func:`_mac`) plus the distance term."""
    scale = max(1.0, np.abs(prev_lam).max())
    return (1.0 - fl._mac(prev_vec, vec, prod)) + 0.1 * np.abs(prev_lam[:, None] - lam[None, :]) / scale


def test_stacked_track_costs_are_track_costs(bench_grid):
    """The undecided steps' costs, computed for several steps at once in
    LAPACK's order (:func:`_stacked_track_costs`, of which :func:`_track_cost`
    is one step), are the former per-step costs to the bit; with their rows
    then put in the branches' order, those of the branches to round-off
    (the columns' norms summed at other positions): on every step of the
    bench grids, rows in a random order."""
    _, sweep, values, _ = bench_grid
    lam, vec = sweep.solve(sweep.matrices(values), values)
    prev_lam, prev_vec = lam[:-1], vec[:-1]
    prod = fl._exact_products(prev_vec, vec[1:])
    stacked = fl._stacked_track_costs(prev_lam, prev_vec, lam[1:], vec[1:], prod)
    rng = np.random.default_rng(3)
    for j in range(prod.shape[0]):
        same = _per_step_cost(prev_lam[j], prev_vec[j], lam[j + 1], vec[j + 1], prod[j])
        assert stacked[j].tobytes() == same.tobytes()
        assert fl._track_cost(prev_lam[j], prev_vec[j], lam[j + 1], vec[j + 1], prod[j]).tobytes() == same.tobytes()
        order = rng.permutation(lam.shape[1])
        expected = _per_step_cost(prev_lam[j][order], prev_vec[j][:, order], lam[j + 1], vec[j + 1], prod[j][order])
        np.testing.assert_allclose(stacked[j][order], expected, rtol=0.0, atol=1e-14)


def test_single_precision_products_conjugate_after_the_cast(bench_grid):
    """The screen's products from the vectors cast to ``complex64`` and then
    conjugated are those of the conjugates cast, to the bit (rounding
    commutes with the sign change)."""
    _, sweep, values, _ = bench_grid
    lam, vec = sweep.solve(sweep.matrices(values), values)
    _, prod = fl._step_products(lam[0], vec[0], lam[1:], vec[1:], dtype=np.complex64)
    prev = np.conjugate(vec[:-1]).astype(np.complex64)
    expected = np.matmul(prev.transpose(0, 2, 1), vec[1:].astype(np.complex64))
    assert prod.tobytes() == expected.tobytes()
