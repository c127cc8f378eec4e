"""The fast, fixed-seed part of benchmarks/fuzz.py: hostile and careless input through the
command line, every case a clean exit (0, 1 or 2, an ``error:`` line, no traceback)."""
from __future__ import annotations

import collections
import contextlib
import random
import sys
import tempfile
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import fuzz  # noqa: E402


@pytest.mark.slow
def test_fuzzed_input_is_always_handled():
    warnings.simplefilter("ignore")
    tried, bad = fuzz.fuzz(400, seed=0)
    assert tried == 400
    assert not bad, "\n".join(f"[{k}] {' '.join(a[:5])}: {p}" for k, a, p, _ in bad[:10])


@pytest.mark.slow
def test_the_fuzz_cases_reach_every_outcome():
    """Not a vacuous harness: the cases give valid diagrams, bad input and runs."""
    warnings.simplefilter("ignore")
    rng = random.Random(1)
    codes = collections.Counter()
    with tempfile.TemporaryDirectory() as d, contextlib.chdir(d):
        for n in range(150):
            folder = Path(d) / str(n)
            folder.mkdir()
            argv = fuzz.case(fuzz.KINDS[n % len(fuzz.KINDS)], rng, folder)
            if argv:
                code, err, escaped = fuzz.call(argv)
                codes[(argv[0] if argv else "", code)] += 1
    assert codes[("validate", 0)] > 0 and codes[("validate", 2)] > 20
    assert sum(v for (cmd, _), v in codes.items() if cmd == "run") > 10
