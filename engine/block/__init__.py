"""The block API (what a block declares and computes), the helpers block code may call, the
registry of block types and user plugins, and the palette's documentation."""
from blocksim.engine.block.api import ALL, REQUIRED, Block, Functions, Param, fit  # noqa: F401
from blocksim.engine.block.helpers import bc, helper, history_at, history_span  # noqa: F401
