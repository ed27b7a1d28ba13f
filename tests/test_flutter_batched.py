"""The flutter sweep's stacked solves and batched tracking (issue 12): the
same state matrices as one system per point, and the same branches as
point-by-point tracking with :func:`twbgen.flutter.track`, ties included."""
import importlib
import math

import numpy as np
import pytest

import twbgen
from twbgen.aeroelastic import structural_modes
from twbgen.case import example_path
from twbgen.modal import energy_fractions, label_modes

fl = importlib.import_module("twbgen.flutter")

SWEEPS = [
    ("table_4_3_cas_m75", "speed", (20.0, 150.0), 27),
    ("nrel5mw_flutter", "omega", (1.5, 3.5), 21),
    ("nrel5mw_flutter", "inflow", (2.0, 30.0), 11),
    # coalescing roots of the 1F branch: steps the batch cannot decide
    ("table_4_8_blade_m75", "omega", (1.0, 60.0), 31),
]


@pytest.mark.parametrize("name, vary, rng, points", SWEEPS)
def test_stacked_state_matrices_equal_one_system_per_point(name, vary, rng, points):
    """``state_matrices`` (speed-affine broadcast, stacked rotor-speed states)
    gives bitwise the matrices of ``system`` point by point."""
    case = twbgen.load_case(example_path(name))
    sweep = fl._Sweep(case, vary, "modal", None)
    values = np.linspace(*rng, points)
    stacked = sweep.matrices(values)
    single = np.stack([sweep.model.system(v).A for v in values])
    if sweep.model.strips is None or sweep.model.affine is not None:
        assert np.array_equal(stacked, single)
    else:
        # rotating strips: the strip speeds of all points go through one
        # matrix product, a single point through BLAS's matrix-vector kernel
        assert np.abs(stacked - single).max() <= 1e-13 * np.abs(single).max()


def _point_by_point(case, vary, rng, points):
    """The former loop: one eigen-solve per point, ``track`` step by step;
    the kept structural branches as flutter() selects them."""
    sweep = fl._Sweep(case, vary, "modal", None)
    values = np.linspace(*rng, points)
    history = []
    for v in values:
        lam, vec, system = sweep.eig(v)
        if history:
            lam, vec = fl.track(history[-1][0], history[-1][1], lam, vec)
        else:
            system0 = system
        history.append((lam, vec))
    struct0 = sweep.struct or sweep.structure_at(values[0])
    w2, phi = structural_modes(struct0, int(case.solver.modes))
    labels = label_modes(energy_fractions(struct0, phi))
    omega_ref = math.sqrt(max(w2[0], 1e-30))
    keep, keep_labels, _ = fl.structural_branches(system0, history[0][0], history[0][1], labels, phi, omega_ref)
    tracked = np.array([h[0] for h in history])
    return tracked[:, keep], keep_labels


@pytest.mark.parametrize("name, vary, rng, points", SWEEPS)
def test_batched_tracking_equals_point_by_point(name, vary, rng, points):
    case = twbgen.load_case(example_path(name))
    expected, labels = _point_by_point(case, vary, rng, points)
    result = fl.flutter(case, vary, rng, points)
    assert result.branch_labels == labels
    if vary == "speed":      # the same matrices bit for bit: the same eigenvalues
        assert np.array_equal(np.asarray(result.growth_rates), expected.real)
        assert np.array_equal(np.asarray(result.frequencies_hz), np.abs(expected.imag) / (2 * math.pi))
    else:                    # matrices equal to round-off (see above): the same branches
        scale = np.abs(expected).max()
        np.testing.assert_allclose(result.growth_rates, expected.real, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(np.asarray(result.frequencies_hz) * 2 * math.pi, np.abs(expected.imag),
                                   rtol=0, atol=1e-11 * scale)


@pytest.mark.parametrize("brent", [False, True])
def test_refinement_reuses_grid_and_brent_solves(brent, monkeypatch):
    """The bracket's ends are grid solves, and the critical point is the last
    point evaluated, not solved again: a crossing adds only the
    refinement's interior evaluations -- Newton's steps and the spectrum
    (eigenvalues only) at the point accepted, or Brent's full solves."""
    case = twbgen.load_case(example_path("table_4_3_cas_m75"))
    solved, spectra = [], []
    original, spectrum = fl._Sweep.solve, fl._Sweep.spectrum

    def recording(self, A, values):
        solved.extend(float(v) for v in values)
        return original(self, A, values)

    def recording_spectrum(self, A, value):
        spectra.append(float(value))
        return spectrum(self, A, value)
    monkeypatch.setattr(fl._Sweep, "solve", recording)
    monkeypatch.setattr(fl._Sweep, "spectrum", recording_spectrum)
    if brent:
        monkeypatch.setattr(fl, "CRITICAL_STEPS", 0)
    result = fl.flutter(case, "speed", (20.0, 150.0), 53)
    monkeypatch.undo()
    grid, extra = solved[:53], solved[53:]
    assert grid == list(np.linspace(20.0, 150.0, 53))
    if brent:
        assert result.critical in extra and not spectra      # no separate solve at the critical point
    else:
        assert extra == [] and spectra == [result.critical]
    assert len(set(extra)) == len(extra) and not set(extra) & set(grid)
    assert len(extra) <= 5


@pytest.mark.parametrize("name, vary, rng, points", SWEEPS + [("nrel5mw_flutter", "omega", (1.5, 3.5), 164)])
def test_grid_from_its_first_chunk_built_before_is_the_same(name, vary, rng, points):
    """``_track_grid`` on the first chunk's state matrices built beforehand
    (:func:`twbgen.flutter._first_chunk`, as :func:`flutter` does for the
    first point's basis) gives the grid of its own evaluation, bit for bit
    (164 rotor speeds: two chunks)."""
    case = twbgen.load_case(example_path(name))
    values = np.linspace(*rng, points)
    own = fl._track_grid(fl._Sweep(case, vary, "modal", None), values, omega_ref=1.0)
    sweep = fl._Sweep(case, vary, "modal", None)
    first, basis = fl._first_chunk(sweep, values)
    assert len(first) == min(points, fl._first_chunk_points(sweep))
    given = fl._track_grid(sweep, values, omega_ref=1.0, first=first)
    assert np.array_equal(own[0], given[0]) and np.array_equal(own[1], given[1])
    assert own[2].keys() == given[2].keys() and all(np.array_equal(own[2][j], given[2][j]) for j in own[2])
    assert np.array_equal(basis, sweep.model.basis(values[0]))
