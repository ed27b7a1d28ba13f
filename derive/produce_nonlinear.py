"""Producer of the nonlinear reduced-model kernels (registered in
``derive.registry``).

* ``nonlinear_projection.py``: per structural variant, the quadratic and
  cubic modal force tensors ``Q[i, r, s]`` (``r <= s``) and ``C[i, r, s, t]``
  (``r <= s <= t``) by spanwise quadrature of the derived generalized forces
  (``derive.nonlinear.force_terms``) against modal test and trial values of
  the field symbols (4-59..4-63, 4-69, 4-70);
* ``nonlinear_reduced.py``: the right-hand side of the reduced aeroelastic
  system ``[eta, eta', lags]`` and a fixed-step RK4 integrator (4.2.2.3).
"""
from __future__ import annotations

import sympy as sp

from derive import energy, nonlinear, weak_form
from derive.codegen import cse_block, render


def _projection_context():
    kernels = []
    for variant in weak_form.VARIANTS:
        symbols, quad, cubic = nonlinear.force_terms(variant.name)
        exprs = [c for _, _, c in quad] + [c for _, _, c in cubic]
        block = cse_block(exprs, prefix="c")
        codes = iter(block.outputs)
        qslots = [{"a": a, "idx": idx, "code": next(codes)} for a, idx, _ in quad]
        cslots = [{"a": a, "idx": idx, "code": next(codes)} for a, idx, _ in cubic]
        used = set().union(*(e.free_symbols for e in exprs)) if exprs else set()
        a_used = sorted({str(s) for s in used if str(s).startswith("a")})
        unpack_a = [(name, int(name[1]) - 1, int(name[2]) - 1) for name in a_used]
        names = [f"{variant.fields[f]}_{d}" for f, d in symbols]
        kernels.append({"name": variant.name, "fields": variant.fields, "symbols": symbols,
                        "symbol_names": names, "temporaries": block.temporaries,
                        "quad": qslots, "cubic": cslots, "unpack_a": unpack_a})
    return {"kernels": kernels, "inertia": _inertia_context()}


def _signature_name(sig):
    """``(2, 1, 0) -> "d2v1"``: displacement, velocity, acceleration factors."""
    return "".join(f"{letter}{n}" for letter, n in zip("dva", sig) if n)


def _inertia_context():
    """Inertia force tables per variant and signature (``derive.nonlinear.inertia_force_terms``)."""
    names = {str(energy.INERTIA[n]): (n, i) for i, n in enumerate(energy.INERTIA_NAMES)}
    kernels = []
    for variant in weak_form.VARIANTS:
        symbols, terms = nonlinear.inertia_force_terms(variant.name)
        rows = [(sig, t) for sig in nonlinear.INERTIA_SIGNATURES for t in terms[sig]]
        block = cse_block([t[-1] for _, t in rows], prefix="c")
        used = set().union(*(t[-1].free_symbols for _, t in rows)) if rows else set()
        unpack = sorted((str(s), names[str(s)][1]) for s in used if str(s) in names)
        codes = iter(block.outputs)
        groups = []
        for sig in nonlinear.INERTIA_SIGNATURES:
            slots = [{"a": a, "idx": d + v + c, "code": next(codes)} for a, d, v, c, _ in terms[sig]]
            groups.append({"name": _signature_name(sig), "sig": sig, "width": 1 + sum(sig), "slots": slots})
        kernels.append({"name": variant.name, "symbols": symbols,
                        "symbol_names": [f"{variant.fields[f]}_{d}" for f, d in symbols],
                        "unpack": unpack, "temporaries": block.temporaries, "groups": groups})
    return {"kernels": kernels,
            "signatures": [(_signature_name(s), s) for s in nonlinear.INERTIA_SIGNATURES]}


def produce():
    return {
        "nonlinear_projection.py": render("nonlinear_projection.py.jinja", **_projection_context()),
        "nonlinear_reduced.py": render("nonlinear_reduced.py.jinja"),
    }
