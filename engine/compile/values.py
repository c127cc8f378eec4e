"""Named raw values (numbers, lists, expressions of each other) evaluated in dependency order:
the context, a subsystem's parameters."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from blocksim.engine.compile import order as order_of
from blocksim.engine.diagram.expr import compile_expression
from blocksim.engine.errors import ExpressionError


def evaluate_entries(raw: Mapping[str, Any], add, failed: set[str],
                     label=lambda k, stage="": "context") -> dict[str, Any]:
    """Evaluate named raw values (numbers, lists, expressions of each other) in dependency
    order. ``add(name, message)`` reports a problem; ``label(name, stage)`` names the entry
    in messages ("context", "parameter"). Names that fail go into ``failed``."""
    names = set(raw)
    deps: dict[str, set[str]] = {}
    exprs = {}
    for k, v in raw.items():
        try:
            e = _compile_value(v, names)
        except ExpressionError as exc:
            add(k, f"{label(k, 'parse')} '{k}': {exc}")
            failed.add(k)
            continue
        exprs[k] = e
        deps[k] = e[1]
    nodes = list(exprs)
    edges = [(d, k) for k, ds in deps.items() for d in ds if d in exprs]
    values: dict[str, Any] = {}
    gens = order_of.generations(nodes, edges)   # (networkx's, remembered per graph)
    if gens is None:
        import networkx as nx
        g = nx.DiGraph()
        g.add_nodes_from(nodes)
        g.add_edges_from(edges)
        cyc = nx.find_cycle(g)
        path = " -> ".join([a for a, _ in cyc] + [cyc[0][0]])
        add(cyc[0][0], f"{label(cyc[0][0], 'cycle')} entries refer to each other in a "
                       f"circle: {path}")
        failed.update(raw)
        return values
    for k in (k for gen in gens for k in gen):
        fn, ds = exprs[k]
        if any(d not in values for d in ds):
            failed.add(k)          # depends on an entry whose problem is reported
            continue
        try:
            values[k] = fn(values)
        except (ArithmeticError, ValueError, TypeError, ExpressionError) as exc:
            add(k, f"{label(k, 'eval')} '{k}': cannot evaluate: {exc}")
            failed.add(k)
    failed.update(set(raw) - set(values) - set(exprs))
    return values


def _names_used(raw) -> set[str]:
    """The names an unevaluated value refers to (empty if it does not parse)."""
    if isinstance(raw, str):
        try:
            return set(compile_expression(raw, None).names)
        except ExpressionError:
            return set()
    if isinstance(raw, (tuple, list)):
        return set().union(*(_names_used(x) for x in raw)) if raw else set()
    return set()


def _compile_value(v, names):
    """A raw YAML value -> (function of the environment, names it uses)."""
    if isinstance(v, bool):
        return (lambda env, v=v: v), set()
    if isinstance(v, (int, float)):
        fv = float(v) if isinstance(v, float) else v
        return (lambda env, fv=fv: fv), set()
    if isinstance(v, str):
        e = compile_expression(v, names)
        return (lambda env, e=e: _plain(e.evaluate(env))), set(e.names)
    if isinstance(v, tuple):
        parts = [_compile_value(x, names) for x in v]
        used = set().union(*[p[1] for p in parts]) if parts else set()
        return (lambda env, parts=parts: [p[0](env) for p in parts]), used
    raise ExpressionError(f"{v!r} is not a number, list or expression")


def _plain(v):
    if isinstance(v, np.ndarray):
        return v.tolist() if v.ndim else float(v)
    if isinstance(v, np.floating):
        return float(v)
    return v
