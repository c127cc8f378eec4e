"""Ctrl-C while machine code loads, compiles or is first called: never lost.

numba and llvmlite call back into Python from C while they compile, load cached code and
resolve a first-class function's address at a compiled function's call (llvmlite's object
cache notifies Python through a ``ctypes`` callback; numba's dispatcher calls Python from C).
A KeyboardInterrupt raised there is printed ("Exception ignored on calling ctypes callback
function") and dropped, or it leaves numba half done and a later call fails with another
error (seen: ``TypeError: _get_wrapper_address() missing 1 required positional argument``),
which the engine took for a block's failure and reran interpreted. Either way the command
went on instead of stopping: a run of 1e5 s interrupted while it loaded ran on for twenty
minutes in the test suite.

:func:`guard` counts every SIGINT while its body runs (the signal still raises
KeyboardInterrupt at once wherever Python can). What it gives the body, an
:class:`Interrupts`, says whether one was lost (noted, and neither propagated nor handled):

- the run checks it whenever the loop returns to Python (``check``: a lost interrupt is
  raised there, so the run stops as after any Ctrl-C, its partial results kept), and marks
  the interrupts it handles itself (``handled``);
- an exception from the body after a lost interrupt becomes the KeyboardInterrupt;
- a body that ends normally with an interrupt still lost raises it at its end.
"""
from __future__ import annotations

import contextlib
import signal
import threading


class Interrupts:
    """The SIGINTs a :func:`guard` noted, and those accounted for."""

    def __init__(self):
        self.noted = 0
        self.seen = 0

    def lost(self) -> bool:
        return self.noted > self.seen

    def handled(self) -> None:
        """The caller caught the KeyboardInterrupt and deals with it."""
        self.seen = self.noted

    def check(self) -> None:
        """Raise KeyboardInterrupt if an interrupt was lost."""
        if self.lost():
            self.seen = self.noted
            raise KeyboardInterrupt


def test_signal(where: str) -> None:
    """A test hook: with ``BLOCKSIM_TEST_SIGNAL=<where>:<SIGNAME>`` the process signals
    itself at that point of a run (``loop-end``: engine/simulate.py, the moment the loop has
    ended, before the results are made; cli.py has the command's points)."""
    import os
    spec = os.environ.get("BLOCKSIM_TEST_SIGNAL", "")
    if spec and spec.partition(":")[0] == where and where not in _SIGNALLED:
        _SIGNALLED.add(where)                  # (once a process)
        os.kill(os.getpid(), getattr(signal, spec.partition(":")[2] or "SIGTERM"))


_SIGNALLED: set = set()


_NONE = Interrupts()            # (outside a guard: nothing noted, nothing lost)
_active: list[Interrupts] = []


def current() -> Interrupts:
    """The innermost guard's record (a record that never loses one outside a guard)."""
    return _active[-1] if _active else _NONE


@contextlib.contextmanager
def guard():
    """The body with SIGINT counted (see the module); inside another guard the same record,
    and a no-op outside the main thread or when SIGINT's handler is not Python's default
    one (ignored in a study's workers, or a caller's own)."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield current()
        return
    rec = Interrupts()

    def note(signum, frame):
        rec.noted += 1
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, note)
    _active.append(rec)
    try:
        yield rec
    except Exception:
        if rec.lost():            # (the interrupt dropped in a callback, and what it broke)
            rec.handled()
            raise KeyboardInterrupt from None
        raise
    finally:
        _active.remove(rec)
        signal.signal(signal.SIGINT, signal.default_int_handler)
    rec.check()
