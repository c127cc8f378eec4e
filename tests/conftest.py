"""Test-session settings.

A compiled run from the command line starts a background build of its structure's
ahead-of-time library (engine/compiled/aot.py). The suite runs hundreds of structures, so it
turns that off (its subprocesses inherit the setting); tests/test_aot.py builds libraries
explicitly and turns it on where it tests it.
"""
import os

os.environ.setdefault("BLOCKSIM_AOT_BACKGROUND", "0")
