"""Producer of the aerodynamic kernels (registered in ``derive.registry``).

``generated/aero_wagner.py`` and ``generated/aero_indicial.py``, table-driven
(no Numba compilation): per model

* the per-point term coefficients of the strip loads and lag equations
  (``derive.aero.flat_terms``), of which the *distinct* expressions are
  printed once, vectorised over the quadrature points (``<model>_coefficients``);
* ``SLOTS`` (operator, row, column) and the index tables ``TERMS`` (per slot:
  operator, row block, column block, quadrature product) and ``PRODUCTS``
  (per distinct product: coefficient, test basis, trial basis, trial span
  derivative), evaluated by one generic quadrature (``assemble_terms``).

``expressions(model)`` returns what the coefficients are (one per slot, in
``SLOTS`` order); the tests compare the kernels with ``lambdify`` of them.
"""
from __future__ import annotations

import sympy as sp

from derive import aero
from derive.codegen import cse_block, render

TITLES = {
    "wagner": ("Incompressible strip aerodynamics (Wagner, two lag states)",
               "thesis 3-23..3-31, 3-29, 4-49..4-51, 5-33..5-41"),
    "indicial": ("Compressible strip aerodynamics (four indicial functions, per-point exponents)",
                 "thesis 3-32..3-91, 4-81..4-103, 5-42..5-52"),
}
FIELD_INDEX = {"v": 0, "p": 1}
LAG_BASIS = 2   # B[2]: trial functions of the lag fields
#: Operators in the order of the generated ``OPERATORS`` and of the output
#: arrays of ``<model>_assemble``; whether their rows / columns are lag fields
#: (offset by ``lag0``).
OPERATORS = ("M", "C", "K", "G", "S2", "S1", "S0", "Lam")
OUTPUT_NAMES = ("Ma", "Ca", "Ka", "G", "S2", "S1", "S0", "Lam")
LAG_ROWS = tuple(op in ("S2", "S1", "S0", "Lam") for op in OPERATORS)
LAG_COLS = tuple(op in ("G", "Lam") for op in OPERATORS)


def expressions(model):
    """``(slots, coefficient expressions, point symbols)`` of ``model``."""
    flat = aero.flat_terms(model)
    return [s for s, _ in flat], [e for _, e in flat], aero.point_symbols(model)


def slot_layout(op, row, col):
    """``(row block, column block, test basis, trial basis, trial span
    derivative)`` of one slot; lag blocks without the ``lag0`` offset."""
    if op in ("M", "C", "K"):
        fj, dz = col
        return FIELD_INDEX[row], FIELD_INDEX[fj], FIELD_INDEX[row], FIELD_INDEX[fj], dz
    if op == "G":
        return FIELD_INDEX[row], col, FIELD_INDEX[row], LAG_BASIS, 0
    if op.startswith("S"):
        fj, dz = col
        return row, FIELD_INDEX[fj], LAG_BASIS, FIELD_INDEX[fj], dz
    return row, col, LAG_BASIS, LAG_BASIS, 0          # Lam


def tables(model):
    """Distinct coefficient expressions and the index tables of ``model``:
    ``(coefficients, products, terms)`` with ``products[k] = (coefficient,
    test basis, trial basis, dz)`` and ``terms[s] = (operator, row block,
    column block, product)`` for slot ``s`` (order of ``expressions``)."""
    slots, exprs, _ = expressions(model)
    coeffs, cindex = [], {}
    products, pindex = [], {}
    terms = []
    for (op, row, col), e in zip(slots, exprs):
        ci = cindex.setdefault(e, len(coeffs))
        if ci == len(coeffs):
            coeffs.append(e)
        rb, cb, fi, fj, dz = slot_layout(op, row, col)
        # Lam is accumulated at every point, the rest only where the model acts:
        # its products are distinct even for an equal coefficient
        key = (ci, fi, fj, dz, op == "Lam")
        pi = pindex.setdefault(key, len(products))
        if pi == len(products):
            products.append(key)
        terms.append((OPERATORS.index(op), rb, cb, pi))
    return coeffs, products, terms


def targets(terms):
    """The distinct blocks the slots add into and the sums that fill them:
    ``(targets, first, extra)`` with ``targets[t] = (operator, row block,
    column block)`` (sorted by operator, like ``terms``), ``first[t]`` the
    product of the first slot of block ``t`` and ``extra`` a list of layers
    ``(blocks, products)``: the second, third, ... slot of the blocks that
    have them (within a layer every block appears once)."""
    index, tlist, contributions = {}, [], []
    for op, rb, cb, pi in terms:
        t = index.setdefault((op, rb, cb), len(tlist))
        if t == len(tlist):
            tlist.append((op, rb, cb))
            contributions.append([])
        contributions[t].append(pi)
    if [t[0] for t in tlist] != sorted(t[0] for t in tlist):
        raise AssertionError("aero term tables not grouped by operator")
    first = [c[0] for c in contributions]
    depth = max(len(c) for c in contributions)
    extra = [([t for t, c in enumerate(contributions) if len(c) > L],
              [c[L] for c in contributions if len(c) > L]) for L in range(1, depth)]
    return tlist, first, extra


def point_factors(model):
    """Split the distinct coefficients into point factors and table inputs.

    Every coefficient is linear in the per-point *inputs* of the kernel (the
    indicial coefficients ``A`` and exponents ``lam``: ``POINT_ARGS[7:]``)::

        c_k = sum_e weight_e  f_{factor_e}(rho, b, U, a, C, sinL, cosL)  X_{input_e}

    with ``X_0 = 1`` and ``X_1.. `` the inputs.  Returns ``(inputs, factors,
    entries)``: the input symbols, the distinct factor expressions (numeric
    constants pulled out) and ``entries[e] = (k, factor, input, weight)``,
    sorted by ``k`` (each coefficient has at least one entry)."""
    coeffs, _products, _terms = tables(model)
    inputs = list(aero.point_symbols(model)[len(aero.POINT_ARGS["wagner"]):])
    factors, findex, entries = [], {}, []
    for k, e in enumerate(coeffs):
        if inputs:
            poly = sp.Poly(sp.expand(e), *inputs)
            items = poly.terms()
        else:
            items = [((), e)]
        for monomial, co in items:
            if sum(monomial) > 1:
                raise AssertionError(f"{model}: coefficient {k} not linear in the kernel inputs")
            m = 1 + monomial.index(1) if sum(monomial) else 0
            weight, rest = sp.factor(co).as_coeff_Mul()
            f = findex.setdefault(rest, len(factors))
            if f == len(factors):
                factors.append(rest)
            entries.append((k, f, m, float(weight)))
    if sorted({e[0] for e in entries}) != list(range(len(coeffs))):
        raise AssertionError(f"{model}: a coefficient without entries")
    return inputs, factors, entries


def speed_powers(model):
    """Power of the flow speed ``U`` in each distinct coefficient (order of
    :func:`tables`), ``-1`` where a coefficient is not a single power of U.

    The strip loads are ``rho b^2 (...)`` (apparent mass), ``rho U b C (...)``
    (circulatory damping, lag decay ``beta U cos(L) / b``) and ``rho U^2 b C
    (...)`` (circulatory stiffness) (thesis 3-23..3-31, 4-49..4-51): every
    coefficient is homogeneous in U, so an operator at speed U is the sum of
    its parts at U = 1 times ``U^power`` (the runtime's speed-affine split of a
    fixed wing and the strip polynomials of a rotating blade use this instead
    of fitting the operators at several speeds)."""
    coeffs, _products, _terms = tables(model)
    U = aero.point_symbols(model)[aero.POINT_ARGS[model].index("U")]
    powers = []
    for e in coeffs:
        degrees = {m[0] for m in sp.Poly(sp.expand(e), U).monoms()} if e.has(U) else {0}
        powers.append(degrees.pop() if len(degrees) == 1 else -1)
    return powers


def coefficient_multiples(model):
    """``(root, ratio)`` of each distinct coefficient (order of :func:`tables`):
    ``c_k = ratio_k c_root`` exactly in the symbolic expressions, ``root`` the
    first coefficient of that family (itself, ratio 1, for the first).

    Jones's approximation of Wagner's function gives its two lag fields
    coefficients in the constant ratios of its weights and decay rates
    (``A = (0.165, 0.335)``, ``beta = (0.0455, 0.3)``, thesis 3-29): their
    quadrature blocks are then constant multiples of each other, which the
    rotating blade's strip sums compute once (``repeated_blocks`` of the
    generated quadrature).  Candidates are the coefficients with the same
    point factors and inputs (:func:`point_factors`); a ratio counts only
    where the quotient of the two expressions cancels to a number."""
    coeffs, _products, _terms = tables(model)
    _inputs, _factors, entries = point_factors(model)
    terms_of = [frozenset((f, m) for k2, f, m, _w in entries if k2 == k) for k in range(len(coeffs))]
    roots, out = [], []
    for k, e in enumerate(coeffs):
        for j in roots:
            if terms_of[j] != terms_of[k]:
                continue
            ratio = sp.cancel(e / coeffs[j])
            if not ratio.free_symbols and ratio != 0:
                out.append((j, float(ratio)))
                break
        else:
            roots.append(k)
            out.append((k, 1.0))
    return out


def _context(model):
    slots, _exprs, _syms = expressions(model)
    coeffs, products, terms = tables(model)
    tlist, first, extra = targets(terms)
    inputs, factors, entries = point_factors(model)
    block = cse_block(factors, prefix="t", array=True)
    starts = [i for i, e in enumerate(entries) if i == 0 or e[0] != entries[i - 1][0]]
    title, cites = TITLES[model]
    return dict(model=model, title=title, cites=cites,
                point_args=aero.POINT_ARGS[model], flow_args=aero.POINT_ARGS["wagner"],
                inputs=[str(x) for x in inputs], block=block, n_coefficients=len(coeffs),
                entries=entries, starts=starts,
                slots=[dict(op=op, row_repr=repr(r), col_repr=repr(c)) for op, r, c in slots],
                products=products, terms=terms, targets=tlist, first=first, extra=extra, operators=OUTPUT_NAMES,
                lag_rows=LAG_ROWS, lag_cols=LAG_COLS,
                speed_powers=speed_powers(model), multiples=coefficient_multiples(model), lag_names=aero.lag_names(model), n_fields=len(aero.INDICIAL_FUNCTIONS),
                n_le=aero.INDICIAL_LAGS + 2, n_poles=aero.INDICIAL_LAGS)


def produce():
    files = {f"aero_{model}.py": render("aero_model.py.jinja", **_context(model))
             for model in ("wagner", "indicial")}
    files["aero_quadrature.py"] = render("aero_quadrature.py.jinja")
    return files
