"""Test-session settings.

A compiled run from the command line starts a background build of its structure's
ahead-of-time library (engine/native/aot.py). The suite runs hundreds of structures, so it
turns that off (its subprocesses inherit the setting); tests/test_aot.py builds libraries
explicitly and turns it on where it tests it.
"""
import os

import pytest

os.environ.setdefault("BLOCKSIM_AOT_BACKGROUND", "0")


#: the files whose tests take longest (numba and LLVM compiling, from ``--durations``):
#: collected first, so that pytest-xdist (``-n auto --dist loadfile``, pyproject.toml), which
#: hands a worker the next file in collection order when it is free, starts them at once and
#: the short files fill in around them instead of the longest file running last, alone
HEAVY_FIRST = ("test_aot.py", "test_implicit.py", "test_compiled.py", "test_first_tier.py",
               "test_expr_kernels.py", "test_layout.py", "test_fuzz.py", "test_sweep.py",
               "test_xcos_export.py", "test_compose_tutorial.py")


def pytest_configure(config):
    # `blocksim cache --warm`'s background stage (engine/native/warmup.py), if it is still
    # compiling: waited for, so that the tests do not compile the engine a second time
    from blocksim.engine.native import warmlock
    warmlock.wait(lambda text: print(f"\n{text}", flush=True))
    # the controller (or a run without xdist) names a file where the collection writes how many
    # tests carry the slow mark, for the summary below; pytest-xdist's workers inherit it
    if not hasattr(config, "workerinput") and "BLOCKSIM_TEST_SPLIT" not in os.environ:
        import tempfile
        fd, path = tempfile.mkstemp(prefix="blocksim-split-")
        os.close(fd)
        os.environ["BLOCKSIM_TEST_SPLIT"] = path
        config._blocksim_split = path


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(session, config, items):
    """Heavy files first (above); and the split between the quick and the slow tests, counted
    before ``-m`` deselects either."""
    rank = {name: i for i, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))   # (stable: a file's
    # tests keep their order)
    path = os.environ.get("BLOCKSIM_TEST_SPLIT")
    if path:
        slow = sum(1 for item in items if item.get_closest_marker("slow"))
        with open(path, "w") as f:
            f.write(f"{len(items) - slow} {slow}")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """Say which part of the suite ran: the quick one (the README's command) leaves out the
    tests marked slow, which `python -m pytest -m slow` runs (.ci/run runs both)."""
    path = getattr(config, "_blocksim_split", None)
    if not path:
        return
    try:
        with open(path) as f:
            quick, slow = (int(v) for v in f.read().split())
    except (OSError, ValueError):
        return
    finally:
        os.unlink(path)
    marker = config.getoption("markexpr") or ""
    if marker == "not slow":
        terminalreporter.write_line(f"quick suite: {quick} tests; the {slow} marked slow are "
                                    "left out (`python -m pytest -m slow` runs them)")
    elif marker == "slow":
        terminalreporter.write_line(f"slow suite: {slow} tests; the {quick} quick ones are "
                                    "left out (`python -m pytest` runs them)")
