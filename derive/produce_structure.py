"""Producer of the structural kernels (registered in ``derive.registry``).

* ``structure_section.py``: box cross-section stiffness ``a_ij`` and inertia
  integrals at one spanwise point, for the CAS and CUS layups;
* ``structure_assembly.py``: Galerkin assembly of M, G, K by spanwise
  quadrature, table-driven: per choice of unknowns (``derive.weak_form.VARIANTS``)
  a term table, the coefficients of its rows and one generic assembly; it also
  exports the contract the runtime indexes by (strain, stiffness and inertia
  index maps, fields per variant).

The ``*_expressions`` functions return the SymPy expressions each kernel
evaluates; the tests compare the kernels with ``lambdify`` of them.
"""
from __future__ import annotations

import ast
import copy
import functools
import re

import sympy as sp

from derive import energy, laminate, section, weak_form
from derive.codegen import cse_block, render
from derive.symbols import STRAIN_NAMES

SECTION_ARGS = ("theta", "h", "l", "d", "beta", "E1", "E2", "G12", "G13", "G23", "nu12", "rho")


@functools.lru_cache(maxsize=None)
def wall_expressions():
    """Wall entries (A22 ... A44) in terms of ply angle, thickness, lamina."""
    entries = laminate.wall_stiffness_entries()
    return tuple(section.WALL), tuple(entries[k] for k in section.WALL)


@functools.lru_cache(maxsize=None)
def section_expressions(layup):
    """``(a_ij upper triangle in terms of wall symbols, inertia integrals)``."""
    A = section.stiffness_matrix(layup)
    upper = tuple(A[i, j] for i in range(8) for j in range(i, 8))
    moments = section.mass_moments()
    second = {"xx": moments["second_xx"], "yy": moments["second_yy"], "xy": moments["second_xy"]}
    inertia = []
    for name in energy.INERTIA_NAMES:
        if name.startswith(("plane_", "rot_")):
            inertia.append(second[name.split("_")[1]])
        else:
            inertia.append(moments[name])
    return upper, tuple(inertia)


def section_numeric(layup, values):
    """Reference evaluation of the SymPy expressions (for tests): ``values``
    maps the ``SECTION_ARGS`` names to numbers; returns (a 8x8, inertia)."""
    names, walls = wall_expressions()
    upper, inertia = section_expressions(layup)
    args = sorted(set().union(*(e.free_symbols for e in walls)), key=str)
    wall_f = sp.lambdify(args, list(walls), "math")
    wall_vals = dict(zip(names, wall_f(*(values[str(a)] for a in args))))
    syms = sorted(set().union(*(e.free_symbols for e in upper + inertia)), key=str)
    f = sp.lambdify(syms, list(upper) + list(inertia), "math")
    lookup = dict(values, **wall_vals)
    out = f(*(lookup[str(a)] for a in syms))
    a = [[0.0] * 8 for _ in range(8)]
    it = iter(out[:len(upper)])
    for i in range(8):
        for j in range(i, 8):
            a[i][j] = a[j][i] = float(next(it))
    return a, tuple(float(v) for v in out[len(upper):])


@functools.lru_cache(maxsize=None)
def rotation_expressions():
    """``(a(beta) upper triangle, inertia(beta))`` in terms of section-axis
    symbols ``a<ij>_l`` and ``<inertia>_l`` (derive.section.section_rotation)."""
    P = section.section_rotation()
    A_l = sp.Matrix(8, 8, lambda i, j: sp.Symbol(f"a{min(i, j) + 1}{max(i, j) + 1}_l", real=True))
    A = (P.T * A_l * P).applyfunc(sp.expand)
    upper = tuple(A[i, j] for i in range(8) for j in range(i, 8))
    inertia = section.inertia_rotation(energy.INERTIA_NAMES)
    return upper, tuple(inertia[nm] for nm in energy.INERTIA_NAMES)


def _names(tree):
    return {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}


class _Inline(ast.NodeTransformer):
    """Temporaries replaced by their (already inlined) expression trees: the
    same operations on the same operands, in the same order."""

    def __init__(self, temporaries):
        self.temporaries = temporaries

    def visit_Name(self, node):
        return copy.deepcopy(self.temporaries[node.id]) if node.id in self.temporaries else node


def _signed_tree(node, inputs, negate=False):
    """An expression tree linear in ``inputs`` as nested ``("+", l, r)``,
    ``("*", l, r)``, input leaves ``("x", name, sign)`` and other leaves
    ``("c", code)``, the minus signs moved onto the inputs: ``a - b = a +
    (-b)``, ``-(a b) = (-a) b`` and ``-(a + b) = (-a) + (-b)`` hold exactly
    in IEEE arithmetic (rounding is symmetric), so the tree computes the
    same bits as the code it was read from (NaNs aside: their signs)."""
    if isinstance(node, ast.Name) and node.id in inputs:
        return ("x", node.id, -1.0 if negate else 1.0)
    if not (_names(node) & inputs):
        code = ast.unparse(node)       # one operand: parenthesized
        return ("c", f"(-({code}))" if negate else f"({code})")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return _signed_tree(node.operand, inputs, not negate)
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
        return ("+", _signed_tree(node.left, inputs, negate),
                _signed_tree(node.right, inputs, negate != isinstance(node.op, ast.Sub)))
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult):
        # linear in the inputs: one factor holds them, the sign goes there
        left_holds = bool(_names(node.left) & inputs)
        return ("*", _signed_tree(node.left, inputs, negate and left_holds),
                _signed_tree(node.right, inputs, negate and not left_holds))
    raise ValueError(f"grouped_outputs: unsupported expression {ast.unparse(node)}")


def _canonical(tree):
    """``(key, leaves)``: the tree with the operands of every sum and
    product in a fixed order (``a + b = b + a``, ``a b = b a``, exactly), as
    a string with the inputs as ``X``, and its input leaves ``(name, sign)``
    in that order."""
    if tree[0] == "x":
        return "X", [(tree[1], tree[2])]
    if tree[0] == "c":
        return tree[1], []
    parts = sorted((_canonical(tree[1]), _canonical(tree[2])), key=lambda part: part[0])
    return f"({parts[0][0]} {tree[0]} {parts[1][0]})", parts[0][1] + parts[1][1]


def grouped_outputs(block, inputs):
    """A CSE block whose outputs are linear in ``inputs`` (names, in the
    order of the kernel's stacked input rows) regrouped for evaluation on
    stacked rows: ``(temporaries, groups)``, ``temporaries`` the block's
    temporaries free of the inputs (``[(name, code)]``), each group
    ``(code, output rows, [(input row, sign)] per placeholder)``: the
    outputs whose expression trees are the same up to the order of the
    operands of sums and products and the signs of the inputs
    (:func:`_signed_tree`, :func:`_canonical`), ``code`` that tree on
    placeholders ``x0, x1, ...`` (each the signed inputs' rows, one per
    occurrence).  The temporaries that hold inputs are inlined (each use
    the same operations), so every output is computed by the same
    floating-point operations as the block's own code, bit for bit."""
    order = {name: k for k, name in enumerate(inputs)}
    held, free = {}, []
    for name, code in block.temporaries:
        tree = _Inline(held).visit(ast.parse(code, mode="eval").body)
        if _names(tree) & order.keys():
            held[name] = tree
        else:
            free.append((name, code))
    groups = {}
    for row, code in enumerate(block.outputs):
        tree = _Inline(held).visit(ast.parse(code, mode="eval").body)
        key, leaves = _canonical(_signed_tree(tree, set(order)))
        rows, columns = groups.setdefault(key, ([], [[] for _ in leaves]))
        rows.append(row)
        for column, (name, sign) in zip(columns, leaves):
            column.append((order[name], sign))
    out = []
    for key, (rows, columns) in groups.items():
        count = iter(range(len(columns)))
        code = re.sub(r"\bX\b", lambda _: f"x{next(count)}", key)
        out.append((code, rows, columns))
    return free, out


def _rotation_context():
    upper, inertia = rotation_expressions()
    block = cse_block(list(upper) + list(inertia), prefix="r", array=True)
    targets = [f"a[..., {i}, {j}]" for i in range(8) for j in range(i, 8)]
    targets += [f"inertia[..., {k}]" for k in range(len(inertia))]
    unpack_a = [(f"a{i + 1}{j + 1}_l", i, j) for i in range(8) for j in range(i, 8)]
    unpack_i = [(nm + "_l", k) for k, nm in enumerate(energy.INERTIA_NAMES)]
    # the stacked evaluation (rotate_section): inputs and outputs as rows,
    # the upper triangle of a then the inertia integrals
    trig, groups = grouped_outputs(block, [name for name, _, _ in unpack_a] + [name for name, _ in unpack_i])
    # the stacked rows: a_local's 64 entries then the inertia integrals
    # (``source``); ``x`` holds every group's inputs, placeholder by
    # placeholder, and ``out`` every group's outputs, group by group
    # (contiguous rows: no gather or scatter per group)
    source = [8 * i + j for _, i, j in unpack_a] + [64 + k for k in range(len(unpack_i))]
    inputs, signs, stacked, out_row = [], [], [], {}
    n_inputs = sum(len(rows) * len(columns) for _, rows, columns in groups)
    start = n_inputs
    for code, rows, columns in groups:
        slices = []
        for column in columns:
            slices.append(f"x[{len(inputs)}:{len(inputs) + len(rows)}]")
            inputs.extend(source[c] for c, _ in column)
            signs.extend(sign for _, sign in column)
        if code == "x0":
            # an entry unchanged by the rotation: read from its input rows
            first = len(inputs) - len(rows)
            out_row.update({row: first + k for k, row in enumerate(rows)})
            continue
        code = re.sub(r"\bx(\d+)\b", lambda m: slices[int(m.group(1))], code)
        stacked.append({"target": f"x[{start}:{start + len(rows)}]", "code": code})
        out_row.update({row: start + k for k, row in enumerate(rows)})
        start += len(rows)
    upper_index = {(i, j): k for k, (_, i, j) in enumerate(unpack_a)}
    a_rows = [out_row[upper_index[min(i, j), max(i, j)]] for i in range(8) for j in range(8)]
    inertia_rows = [out_row[len(unpack_a) + k] for k in range(len(unpack_i))]
    return {"block": block, "targets": targets, "unpack_a": unpack_a, "unpack_inertia": unpack_i,
            "trig": trig, "groups": stacked, "inputs": inputs, "signs": signs if min(signs) < 0.0 else None,
            "n_inputs": n_inputs, "a_rows": a_rows, "inertia_rows": inertia_rows,
            "n_rows": start}


def _section_context():
    names, walls = wall_expressions()
    # positive=True symbols of derive.section / laminate are renamed onto the
    # kernel arguments by name, so one CSE covers each block.
    wall_block = cse_block(walls, prefix="w", array=True)
    layups = []
    for layup in ("CAS", "CUS"):
        upper, inertia = section_expressions(layup)
        block = cse_block(list(upper) + list(inertia), prefix="t", array=True)
        n_upper = len(upper)
        targets = [f"a[..., {i}, {j}]" for i in range(8) for j in range(i, 8)]
        targets += [f"inertia[..., {k}]" for k in range(len(inertia))]
        layups.append({"name": layup.lower(), "layup": layup, "block": block, "targets": targets,
                       "n_upper": n_upper})
    return {"wall_names": names, "wall_block": wall_block, "layups": layups, "rotation": _rotation_context(),
            "inertia_names": energy.INERTIA_NAMES, "args": SECTION_ARGS}


@functools.lru_cache(maxsize=None)
def assembly_expressions(variant_name):
    variant = next(v for v in weak_form.VARIANTS if v.name == variant_name)
    return variant, weak_form.linear_operators(variant)


def stiffness_index():
    """``[(name, i, j)]`` of the stiffness symbols ``a_ij`` (upper triangle)
    by their position in ``derive.energy.STIFFNESS``, not by parsing names."""
    S = energy.STIFFNESS
    return [(str(S[i, j]), i, j) for i in range(S.rows) for j in range(i, S.cols)]


def _assembly_context():
    positions = {name: (i, j) for name, i, j in stiffness_index()}
    kernels = []
    for variant in weak_form.VARIANTS:
        _, ops = assembly_expressions(variant.name)
        exprs, slots = [], []
        for opi, op in enumerate(("M", "G", "K")):
            for term in ops[op]:
                # the per-point value of cf is the local cf_p in the kernel
                exprs.append(term.coeff.subs(sp.Symbol("cf", real=True), sp.Symbol("cf_p", real=True)))
                slots.append({"op": op, "opi": opi, "fi": term.test[0], "di": term.test[1],
                              "fj": term.trial[0], "dj": term.trial[1]})
        block = cse_block(exprs, prefix="c")
        for slot, code in zip(slots, block.outputs):
            slot["code"] = code
        used = {str(s) for s in set().union(*(e.free_symbols for e in exprs))}
        unpack_a = [(name, i, j) for name, (i, j) in sorted(positions.items()) if name in used]
        unpack_i = [(name, k) for k, name in enumerate(energy.INERTIA_NAMES) if name in used]
        kernels.append({"name": variant.name, "fields": variant.fields, "nfields": len(variant.fields),
                        "flap_shear": variant.flap_shear, "edge_shear": variant.edge_shear,
                        "temporaries": block.temporaries, "slots": slots,
                        "unpack_a": unpack_a, "unpack_inertia": unpack_i})
    return {"kernels": kernels, "inertia_names": energy.INERTIA_NAMES, "strain_names": STRAIN_NAMES,
            "stiffness_index": stiffness_index()}


def produce():
    return {
        "structure_section.py": render("structure_section.py.jinja", **_section_context()),
        "structure_assembly.py": render("structure_assembly.py.jinja", **_assembly_context()),
    }
