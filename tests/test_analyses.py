"""The analysis registry (twbgen.analyses): the command line, the Python API
and the sweep share one definition of each option and check."""
import inspect
import json

import numpy as np
import pytest

import twbgen
from twbgen import analyses, cli
from twbgen.analyses.base import OperatingPoint
from twbgen.case import load_example
from twbgen.errors import CaseError


@pytest.fixture(scope="module")
def box():
    return load_example("table_2_5_cas")


@pytest.fixture(scope="module")
def wing():
    return load_example("table_4_3_cas_m75")


def test_every_analysis_is_a_subcommand_and_an_api_function():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name in analyses.names():
        assert name in sub.choices
        assert callable(getattr(twbgen, name))
        assert cli.COMMANDS[name] == "twbgen.analyses:command"
    # the API signature is the command's options
    sig = inspect.signature(twbgen.flutter)
    assert list(sig.parameters)[:6] == ["case", "vary", "range", "points", "route", "switch"]
    assert sig.parameters["points"].default == 41
    # twbgen.lco is still the module of the LCO helpers, and callable
    from twbgen import lco
    assert callable(lco.classify) and callable(twbgen.lco)


def test_command_line_defaults_come_from_the_options(capsys):
    parser = cli.build_parser()
    args = parser.parse_args(["flutter", "x", "--vary", "speed", "--range", "1", "2"])
    assert (args.points, args.route, args.switch) == (41, "modal", "follow")
    args = parser.parse_args(["campbell", "x", "--range", "0", "1"])
    assert args.points == 26


@pytest.mark.parametrize("call, fragment", [
    (lambda c: twbgen.modes(c, count=-1), "--count: must be >= 1"),
    (lambda c: twbgen.modes(c, count=2.7), "--count: must be an integer"),
    (lambda c: twbgen.modes(c, count=43), "--count: 43 modes requested, but the case has 42"),
    (lambda c: twbgen.flutter(c, vary="speed", range=(20, 150), points=1), "--points: must be >= 2"),
    (lambda c: twbgen.flutter(c, vary="speed", range=(150, 20)), "--range: LO must be < HI"),
    (lambda c: twbgen.flutter(c, vary="altitude", range=(1, 2)), "--vary: must be one of"),
    (lambda c: twbgen.lco(c, vary="speed", at=100, t_end=-1), "--t-end: must be > 0"),
    (lambda c: twbgen.bifurcation(c, vary="speed", range=(1, 2), steps=0), "--steps: must be >= 1"),
    (lambda c: twbgen.campbell(c, range=(-1, 2)), "--range: rotor speeds"),
])
def test_api_makes_the_command_line_checks(box, call, fragment):
    """Before the registry, twbgen.modes(count=-1 / 2.7) ran (clipped), and
    twbgen.flutter(points=1) missed the flutter point."""
    with pytest.raises(CaseError) as err:
        call(box)
    assert fragment in str(err.value)


def test_cli_and_api_give_the_same_message(box, capsys):
    rc = cli.main(["modes", "table_2_5_cas", "--count", "43"])
    err = capsys.readouterr().err
    with pytest.raises(CaseError) as api:
        twbgen.modes(box, count=43)
    assert rc == 2 and err.strip() == f"twbgen: {api.value}"


def test_operating_point(wing):
    op = OperatingPoint.of(wing)
    assert op.speed == wing.operating.speed
    moved = op.at("mach", 0.2, wing.aero.speed_of_sound)
    assert moved.speed == pytest.approx(0.2 * wing.aero.speed_of_sound)
    c = moved.apply(wing)
    assert c.operating.mach == pytest.approx(0.2) and c.operating.speed == pytest.approx(moved.speed)
    assert op.apply(wing) is wing
    # run(case, options, operating_point) == run on the moved case
    opts = analyses.prepare("modes", wing, {"count": 2})
    a = analyses.get("modes").run(wing, opts, OperatingPoint(0.0, 0.0, 5.0, 0.0))
    b = twbgen.modes(wing.with_overrides({"operating.omega": 5.0, "operating.speed": 0.0}), count=2)
    assert a.frequencies_hz == b.frequencies_hz
    c = twbgen.modes(wing, count=2, operating_point={"omega": 5.0, "speed": 0.0})
    assert c.frequencies_hz == b.frequencies_hz
    with pytest.raises(CaseError, match="operating_point: unknown parameter 'rpm'"):
        twbgen.modes(wing, operating_point={"rpm": 3})


def test_results_along_a_parameter_convert_to_xarray(wing):
    pytest.importorskip("xarray")
    r = twbgen.flutter(wing, vary="speed", range=(20.0, 150.0), points=11)
    ds = r.to_xarray()
    assert ds["growth_rate"].dims == ("speed", "branch")
    assert ds["speed"].values.tolist() == r.values
    assert list(ds["branch"].values) == r.branch_labels
    assert np.array_equal(ds["frequency_hz"].values, np.asarray(r.frequencies_hz))
    assert ds.attrs["critical"] == r.critical
    json.dumps(cli.jsonable(r.to_json_dict()))
    cam = twbgen.campbell(load_example("nrel5mw"), range=(0.0, 1.2), points=3, count=3)
    dc = cam.to_xarray()
    assert dc["frequency_hz"].dims == ("mode", "omega") and dc["omega"].values.tolist() == cam.omega_rad_s


def test_every_sweepable_analysis_declares_its_outputs(wing):
    for name in analyses.sweepable():
        mod = analyses.get(name)
        assert callable(mod.outputs) and callable(mod.scalars)
    assert set(analyses.sweepable()) >= {"modes", "flutter", "lco", "bifurcation", "response"}


@pytest.mark.parametrize("env, expected", [({}, "1"), ({"TWBGEN_THREADS": "3"}, "3"),
                                           ({"OPENBLAS_NUM_THREADS": "2"}, "2")])
def test_one_blas_thread_per_process_by_default(env, expected):
    """Set before numpy loads (importing twbgen first), overridable."""
    import os
    import subprocess
    import sys
    from pathlib import Path
    base = {k: v for k, v in os.environ.items()
            if k not in twbgen.THREAD_VARIABLES and k != "TWBGEN_THREADS"}
    base["PYTHONPATH"] = str(Path(__file__).resolve().parents[1] / "src")
    code = ("import sys, os, twbgen; assert 'numpy' not in sys.modules; import numpy; "
            "print(os.environ['OPENBLAS_NUM_THREADS'], os.environ['OMP_NUM_THREADS'])")
    out = subprocess.run([sys.executable, "-c", code], env={**base, **env}, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    blas, omp = out.stdout.split()
    assert blas == expected and omp == env.get("TWBGEN_THREADS", "1")


def test_progress_updates_only_on_a_terminal(capsys, monkeypatch):
    """Piped stderr used to receive every '\\r' update of flutter/campbell."""
    monkeypatch.delenv("TWBGEN_PROGRESS", raising=False)
    argv = ["flutter", "table_4_3_cas_m75", "--vary", "speed", "--range", "20", "150", "--points", "5"]
    assert cli.main(argv) == 0
    assert "\r" not in capsys.readouterr().err
    monkeypatch.setenv("TWBGEN_PROGRESS", "1")       # as on a terminal
    # one update per chunk of stacked eigen-solves (two points a chunk here),
    # the last at the end
    import importlib
    monkeypatch.setattr(importlib.import_module("twbgen.flutter"), "CHUNK_ENTRIES", 2 * 28 * 28)
    assert cli.main(argv) == 0
    err = capsys.readouterr().err
    assert err.count("\rflutter: ") == 3 and "\rflutter: 2/5 " in err and "\rflutter: 4/5 " in err
    assert err.endswith("5/5 speed = 150\n")


@pytest.mark.skipif(not __import__("sys").platform.startswith("linux"), reason="glibc's allocator options")
@pytest.mark.parametrize("env, faults_expected", [({}, False), ({"TWBGEN_MALLOC": "system"}, True)])
def test_large_temporaries_reuse_their_pages(env, faults_expected):
    """Importing twbgen keeps NumPy's large temporaries on the heap: an
    NREL 5-MW rotor-speed sweep repeated faults almost no fresh pages in
    (measured 3 a sweep; with glibc's defaults about 1700 a sweep, 2400 and
    4 ms of system time before the sweep's temporaries shrank on 2026-12-21;
    the Table 4-3 sweep's temporaries now stay below glibc's adaptive mmap
    threshold either way); ``TWBGEN_MALLOC=system`` leaves the allocator
    alone."""
    import os
    import platform
    import subprocess
    import sys
    from pathlib import Path
    if platform.libc_ver()[0] != "glibc":
        pytest.skip("not glibc")
    base = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_") and k != "TWBGEN_MALLOC"}
    base["PYTHONPATH"] = str(Path(__file__).resolve().parents[1] / "src")
    code = ("import resource, importlib, twbgen\n"
            "from twbgen.case import example_path\n"
            "fl = importlib.import_module('twbgen.flutter')\n"
            "case = twbgen.load_case(example_path('nrel5mw_flutter'))\n"
            "for _ in range(3): fl.flutter(case, 'omega', (1.5, 3.5), 41)\n"
            "r0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt\n"
            "for _ in range(5): fl.flutter(case, 'omega', (1.5, 3.5), 41)\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - r0)")
    out = subprocess.run([sys.executable, "-c", code], env={**base, **env}, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    faults = int(out.stdout.split()[-1]) / 5
    if faults_expected:
        assert faults > 100               # measured: about 1700 a sweep
    else:
        assert faults < 20                # measured: 3
