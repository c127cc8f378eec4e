"""The layout is the architecture: no import circles, the engine apart from the palette, and an
installation that puts one top-level name, ``blocksim``, into site-packages."""
from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _modules(*folders: str) -> dict[str, Path]:
    out = {}
    for folder in folders:
        for p in sorted((ROOT / folder).rglob("*.py")):
            rel = p.relative_to(ROOT).with_suffix("")
            parts = ("blocksim",) + rel.parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


def _imports(mod: str, path: Path) -> set[str]:
    """Every module ``mod`` imports, at its top or inside a function (both count)."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)
            found.update(f"{target}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return found


def _graph(*folders: str) -> nx.DiGraph:
    mods = _modules(*folders)
    g = nx.DiGraph()
    for m, p in mods.items():
        g.add_node(m)
        for t in _imports(m, p):
            if t in mods and t != m:
                g.add_edge(m, t)
    return g


def test_the_engine_modules_import_each_other_without_a_circle():
    g = _graph("engine", "blocks")
    cycles = list(nx.simple_cycles(g))
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles[:5])
    assert g.number_of_nodes() > 40 and g.number_of_edges() > 60   # (the walk saw them)


def test_the_engine_does_not_import_the_concrete_palette():
    for m, p in _modules("engine").items():
        bad = {t for t in _imports(m, p) if t == "blocksim.blocks" or
               t.startswith("blocksim.blocks.")}
        assert not bad, f"{m} imports {sorted(bad)}"


def test_blocks_never_import_the_scheduler_or_the_compiled_path():
    for m, p in _modules("blocks").items():
        bad = {t for t in _imports(m, p) if t.startswith(("blocksim.engine.run",
                                                          "blocksim.engine.native",
                                                          "blocksim.engine.simulate"))}
        assert not bad, f"{m} imports {sorted(bad)}"


def test_every_engine_folder_is_a_package_the_installation_lists():
    text = (ROOT / "pyproject.toml").read_text()
    for d in sorted(p.parent for p in (ROOT / "engine").rglob("__init__.py")):
        name = "blocksim." + ".".join(d.relative_to(ROOT).parts)
        assert f'"{name}"' in text, f"{name} is missing from pyproject.toml's packages"


@pytest.mark.slow
def test_an_installation_has_one_top_level_name(tmp_path):
    """``pip install .`` (into a folder, without dependencies: they are this environment's)
    installs ``blocksim`` and nothing else at the top: ``engine``, ``blocks`` and ``cli`` are
    not importable outside the checkout, ``blocksim.engine`` and the palette are."""
    # (from a copy: setuptools leaves a build/ folder in the tree it builds)
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "runs", "*.egg-info", "__pycache__", ".peers-venv"))
    target = tmp_path / "site"
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                        "--target", str(target), str(src)], capture_output=True, text=True,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    top = {p.name for p in target.iterdir()} - {"bin"}
    top = {n for n in top if not n.endswith((".dist-info", ".egg-info"))}
    assert top == {"blocksim"}, top
    probe = (
        "import importlib, sys\n"
        "import blocksim, blocksim.engine.simulate\n"
        f"assert blocksim.__file__.startswith({str(target)!r}), blocksim.__file__\n"
        "from blocksim.engine.compile.palette import default_registry\n"
        "assert 'dc_motor' in default_registry()\n"
        "for name in ('engine', 'blocks', 'cli'):\n"
        "    try:\n"
        "        importlib.import_module(name)\n"
        "    except ImportError:\n"
        "        continue\n"
        "    sys.exit(f'{name} is importable')\n")
    env = {**os.environ, "PYTHONPATH": str(target)}
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                       cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_loops_cache_knows_its_dependencies():
    """numba keys a cached function on its own file only; engine/run/loop.py records the
    hash of the files whose code its cached functions contain (implicit.py, views.py) and
    compiles again when code loaded from the cache was built from others."""
    from blocksim.engine.run import loop
    import os
    stamp = os.path.join(loop.run_kernel._cache._cache_path, "loop.dependencies")
    with open(stamp, encoding="ascii") as fh:
        assert fh.read().strip() == loop._dependencies_hash()
    want = loop._dependencies_hash()
    assert loop._cache_is_stale("0" * 24, want, cache_hits=1)       # loaded, built from others
    assert loop._cache_is_stale(None, want, cache_hits=1)           # loaded, no record
    assert not loop._cache_is_stale(want, want, cache_hits=1)       # loaded, the same
    assert not loop._cache_is_stale("0" * 24, want, cache_hits=0)   # compiled just now


def test_the_rows_cache_knows_the_loop_it_contains():
    """engine/run/batch.py's run_rows calls the loop through its address, with the loop's
    argument types and views.py's call inlined: it records the hash of loop.py and views.py
    next to its cache, as the loop does for its own dependencies, and compiles again when
    they changed."""
    from blocksim.engine.run import batch
    import os
    stamp = os.path.join(batch.run_rows._cache._cache_path, "batch.dependencies")
    with open(stamp, encoding="ascii") as fh:
        assert fh.read().strip() == batch._dependencies_hash()
