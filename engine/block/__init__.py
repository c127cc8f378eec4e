"""The block API (what a block declares and computes), the helpers block code may call, the
registry of block types and user plugins, and the palette's documentation."""
from blocksim.engine.block.api import ALL, REQUIRED, Block, Param, fit  # noqa: F401
