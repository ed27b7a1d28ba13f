"""Parameter sweeps: ``twbgen sweep`` and ``twbgen plot`` (docs/sweeps.md).

A sweep is the cartesian product of ``--grid KEY=LO:HI:N`` axes (dotted case
keys, as for ``--set``); every point is an independent analysis
(:func:`run_point`, a pure function of the case dictionary, the point's
overrides and the analysis options) returning a flat dict of scalars.

Execution has ONE code path (:func:`run_sweep`): the points are submitted to
an executor and collected as they finish.  The executor is either
:class:`SerialExecutor` (``--workers 0``, in this process) or a
``distributed.Client`` (a ``LocalCluster`` of ``--workers`` single-threaded
worker processes by default, or an existing scheduler with ``--scheduler``).

Results go to a Zarr store (:class:`ResultsStore`, xarray Dataset with the
grid keys as dimensions) as points finish; a rerun of the same command skips
the finished points.  A point that fails records its message in the
``error`` variable and does not stop the sweep.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from twbgen.errors import CaseError, TwbgenError, is_interrupt

STORE_FORMAT = "twbgen-sweep-1"
SCHEDULER_TIMEOUT_S = 5.0
MAX_POINTS = 1_000_000
"""Most points of one sweep (the store's arrays are held in memory)."""
WORKER_TIMEOUT_S = 60.0
"""A Dask sweep stops (resumable) when the scheduler has had no worker for
this long (``TWBGEN_SWEEP_WORKER_TIMEOUT_S``)."""


# ---------------------------------------------------------------------------
# Grid
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Axis:
    """One ``--grid KEY=LO:HI:N`` axis: N values evenly spaced from LO to HI
    (both included; N = 1 gives LO)."""
    key: str
    lo: float
    hi: float
    n: int

    @property
    def values(self) -> np.ndarray:
        if self.n == 1:
            return np.array([self.lo])
        return np.linspace(self.lo, self.hi, self.n)

    def spec(self) -> str:
        return f"{self.key}={self.lo!r}:{self.hi!r}:{self.n}"


def parse_grid(text: str) -> Axis:
    """``"KEY=LO:HI:N"`` -> :class:`Axis`; bad syntax, an unknown key or an
    empty range -> CaseError (exit 2)."""
    from twbgen.case import SECTIONS, _suggest, is_known_key

    opt = f"--grid {text}"
    key, sep, rng = text.partition("=")
    key = key.strip()
    parts = rng.split(":")
    if not sep or not key or len(parts) != 3:
        raise CaseError(f"{opt}: expected KEY=LO:HI:N, e.g. --grid structure.box.ply_angle_deg=-60:60:5")
    if not is_known_key(key):
        what = "is a section, not a key" if key in SECTIONS else f"unknown key{_suggest(key)}"
        raise CaseError(f"--grid {key}: {what} (see 'twbgen keys')")
    from twbgen.case import SCHEMA
    if SCHEMA[key].type not in ("float", "int", "lift_slope"):
        raise CaseError(f"--grid {key}: not a numeric key ({SCHEMA[key].type}); a grid needs numbers "
                        f"(use --set for other keys, one sweep per value)")
    try:
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise CaseError(f"{opt}: LO and HI must be numbers") from None
    try:
        n = int(parts[2])
    except ValueError:
        raise CaseError(f"{opt}: N must be an integer") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise CaseError(f"{opt}: LO and HI must be finite")
    if n < 1:
        raise CaseError(f"{opt}: empty range: N must be >= 1, got {n}")
    if lo > hi:
        raise CaseError(f"{opt}: empty range: LO must be <= HI, got {lo:g} > {hi:g}")
    return Axis(key, lo, hi, n)


def check_axes(axes: list[Axis]) -> None:
    if not axes:
        raise CaseError("--grid: at least one grid axis is required")
    keys = [a.key for a in axes]
    dup = {k for k in keys if keys.count(k) > 1}
    if dup:
        raise CaseError(f"--grid {sorted(dup)[0]}: given more than once")
    total = math.prod(a.n for a in axes)
    if total > MAX_POINTS:
        raise CaseError(f"--grid: {total:,} points ({' x '.join(str(a.n) for a in axes)}); a sweep holds at most "
                        f"{MAX_POINTS:,} (its store is kept in memory): use fewer values or split the sweep")


def points(axes: list[Axis]) -> list[tuple[tuple[int, ...], dict]]:
    """Cartesian product in C order: ``[(index tuple, {key: value}), ...]``."""
    out = []
    for idx in itertools.product(*(range(a.n) for a in axes)):
        out.append((idx, {a.key: float(a.values[i]) for a, i in zip(axes, idx)}))
    return out


def validate_points(case, axes: list[Axis], analysis: str | None = None, options=None) -> None:
    """Every grid value is a valid value of its key in this case, and the
    analysis accepts the case there (checked one axis at a time, the others
    at the case's values): CaseError naming the grid option otherwise.  A
    sweep so refuses what the single command would refuse."""
    from twbgen import analyses
    from twbgen.case import SCHEMA
    mod = analyses.get(analysis) if analysis else None
    check = getattr(mod, "check", None)
    for a in axes:
        for v in a.values:
            value = float(v)
            if SCHEMA[a.key].type == "int":
                if value != int(value):
                    raise CaseError(f"--grid {a.key}: {a.key} is an integer key; value {value:g} is not")
                value = int(value)
            try:
                at = case.with_overrides({a.key: value})
                if check is not None:
                    check(at, options)
            except CaseError as exc:
                raise CaseError(f"--grid {a.key}: value {value:g}: {exc}") from None


def _point_overrides(over: Mapping[str, float]) -> dict:
    from twbgen.case import SCHEMA
    return {k: (int(v) if SCHEMA[k].type == "int" else float(v)) for k, v in over.items()}


# ---------------------------------------------------------------------------
# Analyses (twbgen.analyses): outputs, one point
# ---------------------------------------------------------------------------

def sweepable_analyses() -> tuple[str, ...]:
    from twbgen import analyses
    return analyses.sweepable()


def output_spec(analysis: str, options, case) -> list[tuple[str, str, str, str]]:
    """``[(name, kind, units, long_name)]``; kind "f" (float64) or "s" (string)."""
    from twbgen import analyses
    mod = analyses.get(analysis)
    opts = options if isinstance(options, mod.Options) else mod.Options.from_dict(options)
    return mod.outputs(opts, case)


def _f(x) -> float:
    return float("nan") if x is None else float(x)


def case_payload(case) -> dict:
    """What a worker needs to rebuild the case: the explicitly given values
    (nested, as in the TOML file), the file's name and path."""
    nested: dict = {}
    for key, value in dict(case._given).items():
        node = nested
        *sections, leaf = key.split(".")
        for s in sections:
            node = node.setdefault(s, {})
        node[leaf] = value.tolist() if isinstance(value, np.ndarray) else value
    return {"data": nested, "source": case._source, "path": None if case.path is None else str(case.path)}


def run_point(payload: Mapping, overrides: Mapping, analysis: str, options: Mapping) -> dict:
    """One sweep point: a pure function of its arguments, run on a worker (or
    in this process).  Returns ``{output name: scalar}`` plus ``"error"``
    ("" on success, else the one-line reason; outputs are then NaN / "")."""
    try:
        case = _point_case(payload, overrides)
        out = _analyse(case, analysis, options)
        out["error"] = ""
        return out
    except Exception as exc:  # noqa: BLE001 - any failure is recorded, the sweep goes on
        if is_interrupt(exc):   # Ctrl-C inside a kernel: not the point's failure
            raise KeyboardInterrupt from None
        msg = " ".join(str(exc).split()) or type(exc).__name__
        if not isinstance(exc, TwbgenError):
            msg = f"{type(exc).__name__}: {msg}"
        return {"error": msg}


_BASE_CASES: dict = {}
"""This process's validated case of each sweep payload (a worker builds it
once, not once per point)."""


def _point_case(payload: Mapping, overrides: Mapping):
    """The case at a sweep point: ``case_from_dict(payload, overrides)``.
    The payload's own case is built once per process and moved to the point
    by :meth:`~twbgen.case.Case.with_overrides` (the same validation; with
    no ``structure.*`` key among the overrides the validated structure is
    reused, so no blade file is read again per point)."""
    from twbgen.case import case_from_dict
    path = None if payload["path"] is None else Path(payload["path"])
    key = json.dumps([payload["data"], payload["source"], payload["path"]], sort_keys=True, default=str)
    base = _BASE_CASES.get(key)
    if base is None:
        try:
            base = case_from_dict(payload["data"], source=payload["source"], path=path)
        except CaseError:   # e.g. a file missing on this worker: the point's own message
            return case_from_dict(payload["data"], dict(overrides), source=payload["source"], path=path)
        _BASE_CASES.clear()    # one sweep at a time per process
        _BASE_CASES[key] = base
    return base.with_overrides(dict(overrides))


def _analyse(case, analysis: str, options: Mapping) -> dict:
    from twbgen import analyses
    result = analyses.run(analysis, case, options)
    return analyses.get(analysis).scalars(result)


# ---------------------------------------------------------------------------
# Results store
# ---------------------------------------------------------------------------

def _version() -> str:
    try:
        from importlib.metadata import version
        return version("twbgen")
    except Exception:  # noqa: BLE001
        return "unknown"


class ResultsStore:
    """The sweep's Zarr store.  The client is the only writer.  Outputs are
    written before the ``done`` flags, so a point killed half-way through a
    flush is simply recomputed on resume (chunk files are written atomically
    by zarr)."""

    def __init__(self, path, axes: list[Axis], spec, attrs: Mapping):
        self.path = Path(path)
        self.axes = axes
        self.spec = spec
        self.attrs = dict(attrs)
        self.shape = tuple(a.n for a in axes)
        self.dims = tuple(a.key for a in axes)
        self.data: dict[str, np.ndarray] = {}
        self._dirty = False

    # -- open / create ------------------------------------------------------
    def open_or_create(self) -> int:
        """Existing store of the same sweep: load it (returns the number of
        finished points).  Another sweep's store: CaseError.  No store: keep
        empty arrays in memory (created on disk at the first flush)."""
        import xarray as xr

        for name, kind, _, _ in self.spec:
            self.data[name] = np.full(self.shape, np.nan) if kind == "f" else np.full(self.shape, "", dtype=object)
        self.data["error"] = np.full(self.shape, "", dtype=object)
        self.data["done"] = np.zeros(self.shape, dtype=bool)
        for stale in self.path.parent.glob(self.path.name + ".partial-*"):
            _remove_tree(stale)   # a first write that was killed before it was complete
        if not self.path.exists():
            return 0
        try:
            ds = xr.open_zarr(self.path, consolidated=False).load()
        except Exception as exc:  # noqa: BLE001
            raise CaseError(f"--out {self.path}: exists and is not a readable sweep store ({exc}); "
                            "choose another --out or delete it") from None
        if ds.attrs.get("sweep_signature") != self.attrs["sweep_signature"]:
            raise CaseError(f"--out {self.path}: holds the results of a different sweep "
                            f"(case, files it reads, grid or analysis options differ); choose another --out "
                            f"or delete it")
        for name in self.data:
            values = ds[name].values
            self.data[name] = values.astype(object) if self.data[name].dtype == object else values.copy()
        return int(self.data["done"].sum())

    def partial_path(self) -> Path:
        return self.path.with_name(f"{self.path.name}.partial-{os.getpid()}")

    def dataset(self):
        import xarray as xr

        coords = {a.key: (a.key, a.values, {"long_name": a.key, "units": _key_unit(a.key)}) for a in self.axes}
        variables = {}
        for name, kind, units, long_name in self.spec:
            values = self.data[name] if kind == "f" else self.data[name].astype(object)
            variables[name] = (self.dims, values, {"units": units, "long_name": long_name})
        variables["error"] = (self.dims, self.data["error"].astype(object),
                              {"long_name": "error message of a failed point ('' if none)"})
        variables["done"] = (self.dims, self.data["done"], {"long_name": "point finished (ok or failed)"})
        return xr.Dataset(variables, coords=coords, attrs=self.attrs)

    def record(self, idx: tuple, result: Mapping, done: bool = True) -> None:
        for name, kind, _, _ in self.spec:
            value = result.get(name)
            if kind == "f":
                self.data[name][idx] = np.nan if value is None else float(value)
            else:
                self.data[name][idx] = "" if value is None else str(value)
        self.data["error"][idx] = str(result.get("error", ""))
        self.data["done"][idx] = bool(done)
        self._dirty = True

    def flush(self, force: bool = False) -> None:
        if not (self._dirty or force):
            return
        ds = self.dataset()
        if not self.path.exists():
            # Written next to the store, then renamed: a kill during the first
            # write leaves no half store at --out (the partial one is removed
            # by the next run), so the sweep can always be rerun.
            tmp = self.partial_path()
            _remove_tree(tmp)
            ds.to_zarr(tmp, mode="w-", zarr_format=3, consolidated=False)
            _publish(tmp, self.path)
        else:
            outputs = [n for n in ds.data_vars if n != "done"]
            ds[outputs].drop_vars(list(ds.coords)).to_zarr(self.path, mode="r+", consolidated=False)
            ds[["done"]].drop_vars(list(ds.coords)).to_zarr(self.path, mode="r+", consolidated=False)
        self._dirty = False


def _remove_tree(path: Path) -> None:
    import shutil
    if path.exists():
        shutil.rmtree(path, ignore_errors=True)


def _publish(tmp: Path, path: Path) -> None:
    """Move a completely written first store into place (atomic rename)."""
    os.replace(tmp, path)


def _key_unit(key: str) -> str:
    from twbgen.case import SCHEMA
    return SCHEMA[key].unit or ""


def open_results(path):
    """The store as an xarray Dataset (loaded)."""
    import xarray as xr

    p = Path(path)
    if not p.exists():
        raise CaseError(f"{path}: no such results store")
    try:
        return xr.open_zarr(p, consolidated=False).load()
    except Exception as exc:  # noqa: BLE001
        raise CaseError(f"{path}: not a readable sweep store ({exc})") from None


# ---------------------------------------------------------------------------
# Executors
# ---------------------------------------------------------------------------

class _Done:
    def __init__(self, value=None, exc=None):
        self._value, self._exc = value, exc

    def result(self):
        if self._exc is not None:
            raise self._exc
        return self._value


class SerialExecutor:
    """In-process executor with the ``submit`` / ``as_completed`` shape of a
    ``distributed.Client``: the points run one after another, lazily, as the
    results are collected."""

    def submit(self, fn, *args, **kwargs):
        return (fn, args)

    def as_completed(self, futures):
        for fut in futures:
            fn, args = fut
            try:
                yield fut, _Done(fn(*args))
            except BaseException as exc:  # noqa: BLE001
                yield fut, _Done(exc=exc)

    def cancel(self, futures):
        pass

    def close(self):
        pass


class DaskExecutor:
    """A ``distributed.Client``: of a new ``LocalCluster`` of ``workers``
    single-threaded worker processes, or of the scheduler at ``address``."""

    def __init__(self, address: str | None = None, workers: int | None = None):
        try:
            from distributed import Client, LocalCluster
        except ModuleNotFoundError:
            raise TwbgenError("sweep: dask.distributed is not installed (pip install 'twbgen[sweep]'); "
                              "--workers 0 runs the sweep in this process") from None
        import logging
        self.cluster = None
        if address:
            try:
                self.client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
            except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ...
                raise TwbgenError(f"--scheduler {address}: no Dask scheduler answered within "
                                  f"{SCHEDULER_TIMEOUT_S:g} s ({type(exc).__name__})") from None
        else:
            n = int(workers or os.cpu_count() or 1)
            # The worker processes start with SIGINT ignored (Python keeps an
            # inherited SIG_IGN): Ctrl-C in the terminal reaches the whole
            # process group, and only this process should handle it (cancel,
            # flush, "interrupted") instead of every worker printing a traceback.
            with _sigint_ignored():
                self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def n_workers(self) -> int:
        try:
            return len(self.client.scheduler_info().get("workers", {}))
        except Exception:  # noqa: BLE001 - a scheduler that went away has no workers
            return 0

    def as_completed(self, futures):
        """Futures as they finish; stops with TwbgenError when the scheduler
        has had no worker for ``WORKER_TIMEOUT_S`` (it would wait forever)."""
        from distributed import as_completed
        try:
            timeout = float(os.environ.get("TWBGEN_SWEEP_WORKER_TIMEOUT_S", WORKER_TIMEOUT_S))
        except ValueError:
            raise CaseError("TWBGEN_SWEEP_WORKER_TIMEOUT_S: must be a number of seconds") from None
        pending = as_completed(futures)
        idle_since, checked = None, 0.0
        with _deferred_sigint() as sigint:
            while not pending.is_empty():
                sigint.check()
                batch = pending.next_batch(block=False) if pending.has_ready() else []
                if batch:
                    idle_since = None
                    for fut in batch:
                        yield fut, fut
                    continue
                if time.monotonic() - checked >= 0.5:
                    checked = time.monotonic()
                    if self.n_workers() == 0:
                        idle_since = idle_since or checked
                        if checked - idle_since > timeout:
                            raise TwbgenError(f"sweep: the Dask scheduler has had no worker for {timeout:g} s "
                                              f"({pending.count()} points pending); the finished points are in "
                                              f"the store, rerun when workers are back to resume")
                    else:
                        idle_since = None
                time.sleep(0.05)

    def cancel(self, futures):
        try:
            self.client.cancel(list(futures))
        except Exception:  # noqa: BLE001
            pass

    def close(self):
        import logging
        # closing after a Ctrl-C or lost workers: no log noise, one line from
        # the CLI.  Above CRITICAL, and on every logger of those packages (they
        # set their own levels): the in-process scheduler logs a CRITICAL
        # "Closed comm ... lost-data" with a traceback when the client closes
        # while it reports the cancelled points' results lost.
        quiet = ("distributed", "tornado", "asyncio")
        names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] in quiet]
        for name in quiet + tuple(names):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        try:
            self.client.close()
        except Exception:  # noqa: BLE001
            pass
        finally:
            if self.cluster is not None:
                try:
                    self.cluster.close()
                except Exception:  # noqa: BLE001
                    pass


class _deferred_sigint:
    """Context: a Ctrl-C is recorded and raised as KeyboardInterrupt at the
    next :meth:`check`, never inside a call into the Dask client (an
    interrupt there makes distributed log a traceback of its own)."""

    def __enter__(self):
        import signal
        import threading
        self.hit, self._old = False, None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        self.hit = True

    def check(self):
        if self.hit:
            raise KeyboardInterrupt

    def __exit__(self, *exc):
        import signal
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


class _sigint_ignored:
    """Context: SIGINT ignored (main thread only; elsewhere a no-op)."""

    def __enter__(self):
        import signal
        import threading
        self._old = None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        return self

    def __exit__(self, *exc):
        import signal
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


def _numba_cache_env() -> None:
    """The local workers inherit this process's environment, so they use the
    same Numba cache (``NUMBA_CACHE_DIR`` if set, as ``make`` does, else
    Numba's ``__pycache__`` next to the generated kernels): the kernels
    compile once, not once per worker or per point.  Workers of a remote
    scheduler use their own environment (set NUMBA_CACHE_DIR there)."""
    cache = os.environ.get("NUMBA_CACHE_DIR")
    if cache:
        Path(cache).mkdir(parents=True, exist_ok=True)


# ---------------------------------------------------------------------------
# Progress
# ---------------------------------------------------------------------------

class Progress:
    """Sweep progress on stderr: a line per second on a terminal, a line
    per ``PIPE_EVERY_S`` otherwise (a log file gets a readable record, not
    a stream of updates), and the last line always."""
    PIPE_EVERY_S = 30.0

    def __init__(self, total: int, already: int, stream=None, enabled: bool = True, every_s: float | None = None):
        from twbgen.progress import is_terminal
        self.total, self.done0, self.done = total, already, already
        self.failed = 0
        self.stream = stream or sys.stderr
        self.enabled = enabled
        if every_s is None:
            every_s = 1.0 if is_terminal(self.stream) else self.PIPE_EVERY_S
        self.every_s = every_s
        self.t0 = time.perf_counter()
        self._last = -1e9
        self._shown = -1

    def update(self, failed: bool, force: bool = False) -> None:
        self.done += 1
        self.failed += bool(failed)
        self.show(force)

    def line(self) -> str:
        dt = time.perf_counter() - self.t0
        new = self.done - self.done0
        rate = new / dt if dt > 0 else 0.0
        left = self.total - self.done
        eta = f"{left / rate:.0f} s" if rate > 0 else "?"
        return (f"sweep: {self.done}/{self.total} points ({self.failed} failed), "
                f"{rate:.2f} points/s, {eta} left")

    def show(self, force: bool = False) -> None:
        now = time.perf_counter()
        if self.enabled and (force or now - self._last >= self.every_s or self.done == self.total):
            if self.done == self._shown:
                return
            print(self.line(), file=self.stream, flush=True)
            self._last, self._shown = now, self.done


# ---------------------------------------------------------------------------
# The sweep
# ---------------------------------------------------------------------------

@dataclass
class SweepResult:
    out: str
    analysis: str
    grid: list
    total: int
    done: int
    failed: int
    computed: int
    skipped: int
    elapsed_s: float
    executor: str
    title: str = ""
    store: Any = field(default=None, repr=False)

    def to_json_dict(self) -> dict:
        return {"out": self.out, "analysis": self.analysis, "grid": self.grid, "total": self.total,
                "done": self.done, "failed": self.failed, "computed": self.computed, "skipped": self.skipped,
                "elapsed_s": self.elapsed_s, "executor": self.executor}

    def format_table(self) -> str:
        lines = [f"sweep of {self.title!r}: {self.analysis} over {' x '.join(self.grid)}",
                 f"  store      {self.out}",
                 f"  points     {self.done}/{self.total} done ({self.failed} failed); "
                 f"{self.computed} computed now, {self.skipped} from the store",
                 f"  executor   {self.executor}",
                 f"  time       {self.elapsed_s:.2f} s"]
        return "\n".join(lines)

    def plot(self, path) -> None:
        plot_results(self.out, path)

    def to_xarray(self):
        """The results store as an xarray Dataset (grid keys as dimensions)."""
        return open_results(self.out)


def case_inputs_digest(case) -> str | None:
    """SHA-256 of what the case read from other files (blade property
    files, blade sets): the resolved case, every table included, without
    the files' paths.  ``None`` for a case that reads no file (its payload
    is all there is)."""
    s = case.structure.sections
    if s is None or s.file is None:
        return None
    data = case.to_dict()
    data.get("structure", {}).get("sections", {}).pop("file", None)
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()


def sweep_signature(payload: Mapping, axes: list[Axis], analysis: str, options: Mapping,
                    inputs: str | None = None) -> str:
    """The identity of a sweep: case, grid, analysis and its options, and
    (``inputs``) the contents of the files the case reads, so that a resumed
    sweep never mixes results from before and after a blade file changed."""
    ident = {"case": payload["data"], "grid": [a.spec() for a in axes], "analysis": analysis, "options": options}
    if inputs is not None:
        ident["inputs"] = inputs
    text = json.dumps(ident, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def run_sweep(case, axes: list[Axis], analysis: str, options: Mapping, out, *, workers: int | None = None,
              scheduler: str | None = None, max_points: int | None = None, progress: bool = True,
              flush_every_s: float = 1.0, executor=None) -> SweepResult:
    """Run (or resume) a sweep; see the module docstring.  ``workers = 0``
    runs in this process; ``max_points`` stops after that many newly computed
    points (the store is then resumable)."""
    from twbgen import analyses
    from twbgen.analyses.sweep import check_out, grid_conflicts
    t0 = time.perf_counter()
    check_axes(axes)
    if analysis not in sweepable_analyses():
        raise CaseError(f"--analysis: must be one of {', '.join(sweepable_analyses())}, got {analysis!r}")
    sub = analyses.prepare(analysis, case, options)
    grid_conflicts(axes, sub)
    validate_points(case, axes, analysis, sub)
    check_out(out)
    options = sub.to_dict()
    spec = output_spec(analysis, sub, case)
    payload = case_payload(case)
    attrs = {"format": STORE_FORMAT, "title": case.title, "case": json.dumps(payload["data"], sort_keys=True),
             "case_source": str(payload["source"]), "analysis": analysis,
             "analysis_options": json.dumps(options, sort_keys=True), "grid": json.dumps([a.spec() for a in axes]),
             "software": "twbgen", "software_version": _version(),
             "sweep_signature": sweep_signature(payload, axes, analysis, options, case_inputs_digest(case))}
    store = ResultsStore(out, axes, spec, attrs)
    if not Path(out).resolve().parent.is_dir():
        raise CaseError(f"--out: no such directory: {Path(out).resolve().parent}")
    already = store.open_or_create()
    todo = [(idx, over) for idx, over in points(axes) if not store.data["done"][idx]]
    if max_points is not None:
        todo = todo[:max(0, int(max_points))]
    total = int(np.prod(store.shape))

    own_executor = executor is None
    if executor is None:
        if workers == 0 and not scheduler:
            executor = SerialExecutor()
        else:
            _numba_cache_env()
            executor = DaskExecutor(scheduler, workers)
    name = type(executor).__name__
    if isinstance(executor, DaskExecutor):
        name = f"dask scheduler {scheduler}" if scheduler else f"dask LocalCluster, {len(executor.client.scheduler_info()['workers'])} workers"
    else:
        name = "serial (this process)"
    prog = Progress(total, already, enabled=progress)
    prog.failed = int((store.data["error"] != "").sum())
    if progress:   # at once: how big the sweep is
        print(f"sweep: {total} points ({' x '.join(str(a.n) for a in axes)}), {already} in the store, "
              f"{len(todo)} to compute now", file=sys.stderr, flush=True)
    computed = 0
    futures = []
    try:
        last_flush = time.perf_counter()
        futures = [executor.submit(run_point, payload, _point_overrides(over), analysis, options)
                   for idx, over in todo]
        index = {id(f): idx for f, (idx, _) in zip(futures, todo)}
        for key, fut in executor.as_completed(futures):
            idx = index[id(key)]
            finished = True
            try:
                res = fut.result()
            except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker: not the point's fault
                if is_interrupt(exc):
                    raise KeyboardInterrupt from None
                res = {"error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"}
                finished = False      # recorded, but retried by the next run
            store.record(idx, res, done=finished)
            computed += 1
            prog.update(bool(res.get("error")))
            if time.perf_counter() - last_flush >= flush_every_s:
                store.flush()
                last_flush = time.perf_counter()
        store.flush(force=not Path(out).exists())
        prog.show(force=bool(todo))
    finally:
        store.flush()
        if own_executor:
            if futures:
                executor.cancel(futures)
            executor.close()
    done = int(store.data["done"].sum())
    failed = int((store.data["error"] != "").sum())
    return SweepResult(str(out), analysis, [a.spec() for a in axes], total, done, failed, computed,
                       already, time.perf_counter() - t0, name, case.title, store)


# ---------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------

def plot_results(path, out_png, var: str | None = None, lines: bool = False) -> str:
    """Line plots (one grid key) or a map (two grid keys) of a store;
    ``lines`` with two grid keys: one curve per value of the second key."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ds = open_results(path)
    dims = [d for d in ds["done"].dims]
    floats = [n for n in ds.data_vars if ds[n].dtype.kind == "f"]
    if var is not None:
        names = [var] if isinstance(var, str) else list(var)
        for v in names:
            if v not in ds.data_vars:
                raise CaseError(f"--var {v}: not in the store (variables: {', '.join(floats)})")
            if ds[v].dtype.kind != "f":
                raise CaseError(f"--var {v}: not a numeric variable")
        floats = names
    if not floats:
        raise CaseError(f"{path}: no numeric variable to plot")
    title = f"{ds.attrs.get('title', '')}: {ds.attrs.get('analysis', '')}"
    if len(dims) == 1:
        x = ds[dims[0]].values
        groups: dict[str, list[str]] = {}
        for n in floats:
            groups.setdefault(ds[n].attrs.get("units", ""), []).append(n)
        fig, axs = plt.subplots(len(groups), 1, figsize=(6.4, 2.6 * len(groups) + 0.8), sharex=True, squeeze=False)
        for ax, (units, names) in zip(axs[:, 0], groups.items()):
            for n in names:
                ax.plot(x, ds[n].values, "o-", ms=3, label=n)
            ax.set_ylabel(units or "-")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, ncol=min(4, len(names)))
        axs[-1, 0].set_xlabel(f"{dims[0]} ({ds[dims[0]].attrs.get('units', '')})")
        axs[0, 0].set_title(title, fontsize=9)
    elif len(dims) == 2 and lines:
        xk, ck = dims
        fig, axs = plt.subplots(len(floats), 1, figsize=(6.4, 2.6 * len(floats) + 0.8), sharex=True, squeeze=False)
        for ax, n in zip(axs[:, 0], floats):
            for j, c in enumerate(ds[ck].values):
                ax.plot(ds[xk].values, ds[n].values[:, j], "o-", ms=3, label=f"{ck} = {c:g}")
            ax.set_ylabel(f"{n} ({ds[n].attrs.get('units', '')})")
            ax.grid(True, alpha=0.3)
        axs[0, 0].legend(fontsize=7)
        axs[-1, 0].set_xlabel(f"{xk} ({ds[xk].attrs.get('units', '')})")
        axs[0, 0].set_title(title, fontsize=9)
    elif len(dims) == 2:
        n = floats[0]
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        xk, yk = dims[1], dims[0]
        mesh = ax.pcolormesh(ds[xk].values, ds[yk].values, ds[n].values, shading="nearest")
        fig.colorbar(mesh, ax=ax, label=f"{n} ({ds[n].attrs.get('units', '')})")
        if np.isfinite(ds[n].values).sum() > 3 and len(ds[xk]) > 1 and len(ds[yk]) > 1:
            try:
                ax.contour(ds[xk].values, ds[yk].values, ds[n].values, colors="w", linewidths=0.6)
            except Exception:  # noqa: BLE001
                pass
        ax.set_xlabel(f"{xk} ({ds[xk].attrs.get('units', '')})")
        ax.set_ylabel(f"{yk} ({ds[yk].attrs.get('units', '')})")
        ax.set_title(title, fontsize=9)
    else:
        raise CaseError(f"{path}: {len(dims)} grid keys; plot handles one (lines) or two (map)")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
    return str(out_png)


def run_plot_command(args) -> int:
    out = args.plot or str(Path(args.results).with_suffix(".png"))
    parent = Path(out).resolve().parent
    if not parent.is_dir():
        raise CaseError(f"--plot: no such directory: {parent}")
    var = None
    if args.var:
        var = args.var.split(",") if "," in args.var else args.var
    plot_results(args.results, out, var=var, lines=args.lines)
    print(f"wrote {out}", file=sys.stderr)
    return 0


# ``twbgen.sweep(case, ...)``: the analysis with the command's options and checks.
from twbgen.analyses import callable_module as _callable_module  # noqa: E402

_callable_module(__name__, "sweep")
