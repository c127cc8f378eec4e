"""Sinks: the scope (records its input)."""
from __future__ import annotations

from blocksim.engine.block.api import Block, Param


class Scope(Block):
    """Scope: records its input under a name.

    Equation: none; the input is added to the run's recorded signals under ``name`` (the block
    name when empty), sampled as the diagram's ``record:`` section says.
    Inputs: u (any size). Outputs: none.
    Parameters: name.
    Xcos: CSCOPE / TOWS_c (Xcos scopes have their own clock; in blocksim the sampling is the
    diagram's ``record:`` setting, e.g. ``record: {on: clk}`` for TOWS_c on a clock).
    """

    type_name = "scope"
    category = "sinks"
    xcos = "CSCOPE"
    parameters = (Param("name", "str", "", "recorded name (default: the block's name)"),)

    def setup(self, p):
        self.add_input("u")
        self.records_as = p.name or self.name

    # nothing to compute: the engine records the input signal itself
