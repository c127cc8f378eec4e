"""``blocksim sweep`` and ``blocksim plot-sweep`` (placeholder until the studies land)."""
from __future__ import annotations


def register(sub, add_set) -> None:
    """Add the study subcommands to the ``blocksim`` parser."""
