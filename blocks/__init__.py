"""blocksim's built-in palette. Each module is one palette section."""
from __future__ import annotations

from blocksim.engine.block.registry import classes_in

from blocksim.blocks import events  # noqa: E402  (Xcos's Events palette)
from blocksim.blocks import routing  # noqa: E402  (Xcos's Signal Routing palette)
from blocksim.blocks import sequences  # noqa: E402  (counters, registers)
from blocksim.blocks import discontinuities  # noqa: E402  (quantizer, hysteresis)
from blocksim.blocks import linear  # noqa: E402  (Xcos's linear blocks blocksim lacked)
from blocksim.blocks import tables  # noqa: E402  (lookup tables, signal builder)
from blocksim.blocks import random  # noqa: E402  (Xcos's random generator)
from blocksim.blocks import logic  # noqa: E402  (integers, bits, truth tables, flip-flops)
from blocksim.blocks import matrix  # noqa: E402  (Xcos's Matrix palette)
from blocksim.blocks import continuous, control, controllers, delay, discrete, friction, math_ops, motor, nonlinear, rfpt, sinks, sources

#: general-purpose sections, then the paper's domain blocks (eqs. 1-8 of the RFPT-MRAC paper)
MODULES = (sources, math_ops, nonlinear, continuous, discrete, controllers, delay, sinks,
           motor, friction, rfpt, control)
MODULES += (events,)  # Xcos's Events palette
MODULES += (routing,)
MODULES += (sequences,)
MODULES += (discontinuities,)
MODULES += (linear,)
MODULES += (tables,)
MODULES += (random,)
MODULES += (logic,)
MODULES += (matrix,)
PALETTE = [c for mod in MODULES for c in classes_in(mod)]


def palette():
    """Entry point of the ``blocksim.blocks`` group: the built-in block classes."""
    return list(PALETTE)
