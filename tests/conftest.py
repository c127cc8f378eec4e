"""Test-session settings.

A compiled run from the command line starts a background build of its structure's
ahead-of-time library (engine/native/aot.py). The suite runs hundreds of structures, so it
turns that off (its subprocesses inherit the setting); tests/test_aot.py builds libraries
explicitly and turns it on where it tests it.
"""
import os

os.environ.setdefault("BLOCKSIM_AOT_BACKGROUND", "0")


def pytest_configure(config):
    """`blocksim cache --warm`'s background stage (engine/native/warmup.py), if it is still
    compiling: waited for, so that the tests do not compile the engine a second time."""
    from blocksim.engine.native import warmlock
    warmlock.wait(lambda text: print(f"\n{text}", flush=True))


#: the files whose tests take longest (minutes of numba and LLVM compiling on a 2-core VM,
#: from ``--durations``): collected first, so that pytest-xdist (``-n auto --dist loadfile``,
#: pyproject.toml), which hands a worker the next file in collection order when it is free,
#: starts them at once and the short files fill in around them (collected in file order, the
#: suite took 12m43s on two workers against 19m37s serially, its last files running alone)
HEAVY_FIRST = ("test_aot.py", "test_implicit.py", "test_compiled.py", "test_first_tier.py",
               "test_expr_kernels.py", "test_layout.py", "test_fuzz.py", "test_sweep.py",
               "test_xcos_export.py", "test_compose_tutorial.py")


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))   # (stable: a file's
    # tests keep their order)
