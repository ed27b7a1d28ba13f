"""twbgen: aeroelastic analysis of composite thin-walled beams from generated kernels.

Python API (the commands of the command line, same options and checks;
see :mod:`twbgen.analyses`)::

    case = twbgen.load_case("wing.toml", overrides={"structure.box.ply_angle_deg": -60})
    twbgen.modes(case, count=4)
    twbgen.flutter(case, vary="speed", range=(20, 150))
    twbgen.response(case, vary="speed", at=120)
    twbgen.lco(case, vary="speed", at=112, t_end=60)
    twbgen.bifurcation(case, vary="speed", range=(100, 116), steps=5)
    twbgen.campbell(case, range=(0, 2.6))
    twbgen.continuation(case, vary="speed", range=(100, 130))
    twbgen.sweep(case, grid=["structure.box.ply_angle_deg=-90:90:13"], analysis="flutter",
                 out="plies.zarr", workers=0, vary="speed", range=(20, 150))

``twbgen.flutter``, ``twbgen.lco``, ``twbgen.response``, ``twbgen.campbell``
and ``twbgen.sweep`` are also the modules of those names (``from twbgen
import lco`` still gives the module, with its helpers); calling them calls
the analysis.

Threads: one BLAS/OpenMP thread per process by default (the analyses are
many small eigen-solves; parallelism is over points, ``twbgen sweep``).  The
defaults are environment variables set before numpy is loaded; set
``TWBGEN_THREADS=N`` (or any of the variables in :data:`THREAD_VARIABLES`)
before importing twbgen to use more.

Memory: on glibc, NumPy's large temporaries are kept on the heap
(:func:`_allocator_defaults`); ``TWBGEN_MALLOC=system`` leaves the allocator
alone.
"""
import os as _os
import sys as _sys

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


def _thread_defaults() -> None:
    """One thread per BLAS/OpenMP library unless the user chose otherwise
    (``TWBGEN_THREADS`` or the library's own variable).  Set before numpy is
    imported, so the libraries read it at load; if numpy is loaded already,
    threadpoolctl (when installed) applies the limit at run time."""
    n = _os.environ.get("TWBGEN_THREADS", "1").strip() or "1"
    for var in THREAD_VARIABLES:
        _os.environ.setdefault(var, n)
    if "numpy" in _sys.modules:
        try:
            from threadpoolctl import threadpool_limits
            threadpool_limits(int(_os.environ["OPENBLAS_NUM_THREADS"]))
        except Exception:  # noqa: BLE001 - not installed, or a bad value: leave the libraries alone
            pass


_thread_defaults()

# glibc's malloc options (mallopt): M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD
_MALLOPT = {"trim_threshold": (-1, 256 << 20), "top_pad": (-2, 64 << 20), "mmap_threshold": (-3, 64 << 20)}


def _allocator_defaults() -> None:
    """Keep NumPy's large temporaries on the heap (glibc only).

    A sweep allocates and frees arrays of 0.1-10 MB at every chunk (stacked
    state matrices, eigenvectors, tracking costs); above glibc's mmap
    threshold each is a fresh mapping whose pages fault in on first touch
    and are unmapped on free, about a tenth of a 50-point wing sweep's time.
    With the threshold at 64 MiB (and up to 256 MiB of freed memory kept
    before the heap is trimmed) they reuse the same pages.  Left alone if
    ``TWBGEN_MALLOC=system`` or any ``MALLOC_*`` variable is set, and on
    other C libraries."""
    if _os.environ.get("TWBGEN_MALLOC", "").strip().lower() == "system" or \
            any(k.startswith("MALLOC_") for k in _os.environ) or not _sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import platform
        if platform.libc_ver()[0] != "glibc":
            return
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, ValueError):
        return
    for option, value in _MALLOPT.values():
        mallopt(ctypes.c_int(option), ctypes.c_int(value))


_allocator_defaults()

from twbgen.errors import CaseError, NumericalError, TwbgenError  # noqa: E402

__all__ = ["CaseError", "NumericalError", "OperatingPoint", "TwbgenError", "bifurcation", "campbell",
           "continuation", "flutter", "load_case", "lco", "modes", "response", "sections", "sensitivity", "sweep",
           "tailor"]



def __getattr__(name):
    # Lazy: importing twbgen stays cheap (no scipy, no Numba at import).
    if name == "load_case":
        from twbgen.case import load_case
        return load_case
    if name == "OperatingPoint":
        from twbgen.analyses.base import OperatingPoint
        return OperatingPoint
    import importlib
    import importlib.util
    if name.startswith("_") or name == "analyses":
        raise AttributeError(f"module 'twbgen' has no attribute {name!r}")
    analyses = importlib.import_module("twbgen.analyses")
    if name in analyses.REGISTRY:
        if importlib.util.find_spec(f"twbgen.{name}") is None:
            fn = analyses.api(name)        # e.g. twbgen.modes, twbgen.bifurcation
            globals()[name] = fn
            return fn
        # the analysis's name is also a module of the package (twbgen.lco):
        # the module, made callable (it does so itself at its end, so that a
        # direct ``import twbgen.lco`` gives the callable module too)
        mod = importlib.import_module(f"twbgen.{name}")
        if not callable(mod):
            analyses.callable_module(mod.__name__, name)
        return mod
    raise AttributeError(f"module 'twbgen' has no attribute {name!r}")
