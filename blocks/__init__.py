"""blocksim's built-in palette. Each module is one palette section."""
from __future__ import annotations

from blocksim.engine.block.registry import classes_in

from blocksim.blocks import continuous, control, controllers, delay, discrete, friction, math_ops, motor, nonlinear, rfpt, sinks, sources

#: general-purpose sections, then the paper's domain blocks (eqs. 1-8 of the RFPT-MRAC paper)
MODULES = (sources, math_ops, nonlinear, continuous, discrete, controllers, delay, sinks,
           motor, friction, rfpt, control)
PALETTE = [c for mod in MODULES for c in classes_in(mod)]


def palette():
    """Entry point of the ``blocksim.blocks`` group: the built-in block classes."""
    return list(PALETTE)
