"""engine/compile/order.py: networkx's topological generations, remembered per graph; a
remembered answer is checked against the graph, and a wrong one is never used."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

from blocksim.engine.compile import order

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(tmp_path))
    return tmp_path / "graphs"


def _dag(seed: int, n: int = 60):
    rng = np.random.default_rng(seed)
    nodes = [("o", int(i), int(j)) for i, j in zip(rng.permutation(n), rng.integers(0, 3, n))]
    nodes = list(dict.fromkeys(nodes))
    edges = []
    for a in range(len(nodes)):
        for b in range(a + 1, len(nodes)):
            if rng.random() < 0.06:
                edges.append((nodes[a], nodes[b]))
    perm = rng.permutation(len(nodes))                 # (nodes not listed in order)
    return [nodes[k] for k in perm], edges


def _networkx(nodes, edges):
    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    return [list(gen) for gen in nx.topological_generations(g)]


@pytest.mark.parametrize("seed", range(6))
def test_the_generations_are_networkx_s_computed_and_remembered(cache, seed, monkeypatch):
    nodes, edges = _dag(seed)
    want = _networkx(nodes, edges)
    assert order.generations(nodes, edges) == want
    assert len(list(cache.iterdir())) == 1
    # read back without networkx: a networkx that fails if called
    monkeypatch.setitem(sys.modules, "networkx", None)
    assert order.generations(nodes, edges) == want


def test_a_wrong_remembered_answer_is_refused(cache, monkeypatch):
    nodes, edges = _dag(11)
    want = order.generations(nodes, edges)
    (path,) = cache.iterdir()
    wrong = [list(g) for g in want]
    # three ways of being wrong: a node moved to a later generation (every edge still goes
    # forward, but the layering is no longer the longest path's), a node twice, one missing
    late = wrong[0].pop(0)
    wrong.append([late])
    twice = [list(g) for g in want] + [[want[0][0]]]
    missing = [list(g) for g in want]
    missing[-1].pop()
    for bad in (wrong, twice, missing, "not json"):
        path.write_text(bad if isinstance(bad, str) else json.dumps(bad))
        assert order.generations(nodes, edges) == want
        assert json.loads(path.read_text()) == json.loads(json.dumps(want))   # rewritten


def test_a_graph_with_a_cycle_is_not_remembered(cache):
    assert order.generations(["a", "b", "c"], [("a", "b"), ("b", "c"), ("c", "a")]) is None
    assert not cache.exists() or not list(cache.iterdir())
    assert order.generations(["a"], [("a", "a")]) is None


def test_a_read_only_cache_still_sorts(tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    (ro / "graphs").write_text("a file where the folder would be")
    monkeypatch.setenv("BLOCKSIM_CACHE_DIR", str(ro))
    nodes, edges = _dag(3)
    assert order.generations(nodes, edges) == _networkx(nodes, edges)


@pytest.mark.slow
def test_a_warm_run_of_the_paper_imports_no_networkx(tmp_path):
    """The second compile of the paper's diagram reads its graphs' generations back: the
    compile step's result is the same, and networkx is not imported."""
    paper = str(ROOT / "diagrams" / "mrac_master_slave.yaml")
    code = (
        "import sys, blocksim\n"
        "from blocksim.engine.compile.model import compile_diagram\n"
        f"m = compile_diagram(blocksim.load({paper!r}))\n"
        "print('NX', 'networkx' in sys.modules)\n"
        "print('CALLS', [(c.block, c.ports) for c in m.calls])\n"
        "print('CONTEXT', sorted(m.context.items()))\n")
    env = {**os.environ, "BLOCKSIM_CACHE_DIR": str(tmp_path)}
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True).stdout.splitlines()
    second = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, check=True).stdout.splitlines()
    assert first[0] == "NX True" and second[0] == "NX False"
    assert first[1:] == second[1:] and len(first[1]) > 100
