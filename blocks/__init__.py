"""blocksim's built-in palette. Each module is one palette section."""
from __future__ import annotations

from engine.registry import classes_in

from . import continuous, delay, discrete, math_ops, sinks, sources

PALETTE = [c for mod in (sources, math_ops, continuous, discrete, delay, sinks)
           for c in classes_in(mod)]


def palette():
    """Entry point of the ``blocksim.blocks`` group: the built-in block classes."""
    return list(PALETTE)
