"""Histories of delayed signals, kept by the engine in the run state.

Two kinds, chosen at compile time from the rate of the delayed signal:

- **piecewise constant** (the signal comes from a constant or event-driven block): one entry
  ``(t, value)`` per event that changed it; a read at ``tq`` returns the entry with the largest
  ``t <= tq``: exact, and right-continuous, so that at the instant of a delayed jump the reader
  sees the value after the jump (Xcos's TIME_DELAY does the same; between samples Xcos
  interpolates linearly across the jump, which blocksim does not, see docs/semantics.md); a
  read within the time tolerance (1e-10 s) of an entry reads that entry, as Xcos's events
  within its time tolerance are simultaneous;
- **continuous**: one segment per accepted solver step ``[t0, t1]`` with the signal at four
  nodes (``t0``, ``t0 + h/3``, ``t0 + 2h/3``, ``t1``) taken from the solver's dense output; a read
  interpolates the cubic through them (error O(h⁴), independent of the solver's own
  interpolant). Segments meet at event times with the left value ending one and the right value
  starting the next, so reads are right-continuous there too.

Memory: segments older than ``now - max_delay`` are dropped (they can never be read again);
with no known maximum the history grows (doubling its arrays) and nothing is ever lost.
"""
from __future__ import annotations

from bisect import bisect_right

import numpy as np


class History:
    def __init__(self, size: int, piecewise_constant: bool, max_delay: float | None,
                 capacity: int = 256, time_tolerance: float = 1e-10):
        self.size = size
        self.pc = piecewise_constant
        self.max_delay = max_delay
        self.t0: list[float] = []          # start time of each entry / segment
        self.t1: list[float] = []          # end time (continuous only)
        nodes = 1 if piecewise_constant else 4
        self.vals = np.zeros((capacity, nodes, size))
        self.start = 0                     # index of the oldest kept entry
        self._hint = 0
        self.dropped = 0
        #: a read within this of an entry's time reads that entry (clock times computed as
        #: k*period differ from t - delay by rounding: 10*1e-3 - 0.01 is not 0.0)
        self.ttol = time_tolerance

    # -- writing --------------------------------------------------------------------------
    # vals[i] belongs to t0[i]; entries before ``start`` are dead. When the array is full, the
    # live entries move to the front (the array doubles if more than half of it is live).
    def _slot(self) -> int:
        n = len(self.t0)
        cap = self.vals.shape[0]
        if n == cap:
            live = n - self.start
            new_cap = cap * 2 if live > cap // 2 else cap
            new = np.zeros((new_cap,) + self.vals.shape[1:])
            new[:live] = self.vals[self.start:n]
            self.vals = new
            del self.t0[:self.start]
            if not self.pc:
                del self.t1[:self.start]
            self._hint = max(0, self._hint - self.start)
            self.start = 0
            n = live
        return n

    def append_value(self, t: float, v: np.ndarray) -> None:
        """Piecewise constant: the signal is ``v`` from ``t`` on."""
        if self.t0 and self.t0[-1] == t:   # same instant: the later value wins
            self.vals[len(self.t0) - 1, 0] = v
            return
        i = self._slot()
        self.vals[i, 0] = v
        self.t0.append(t)

    def append_segment(self, t0: float, t1: float, v0, v1, v2, v3) -> None:
        """Continuous: the signal on ``[t0, t1]`` through the four node values."""
        i = self._slot()
        self.vals[i, 0] = v0
        self.vals[i, 1] = v1
        self.vals[i, 2] = v2
        self.vals[i, 3] = v3
        self.t0.append(t0)
        self.t1.append(t1)

    def prune(self, now: float) -> None:
        """Forget entries that no read at ``t >= now`` can reach."""
        if self.max_delay is None:
            return
        horizon = now - self.max_delay * (1 + 1e-9) - 1e-12
        n = len(self.t0)
        k = self.start
        if self.pc:
            # keep the last entry at or before the horizon: it still holds there
            while k + 1 < n and self.t0[k + 1] <= horizon:
                k += 1
        else:
            while k < n - 1 and self.t1[k] < horizon:
                k += 1
        self.dropped += k - self.start
        self.start = k

    # -- reading --------------------------------------------------------------------------
    @property
    def t_start(self) -> float | None:
        return self.t0[self.start] if len(self.t0) > self.start else None

    @property
    def t_end(self) -> float | None:
        if len(self.t0) <= self.start:
            return None
        return self.t0[-1] if self.pc else self.t1[-1]

    def _find(self, tq: float) -> int:
        """Index of the last entry whose start is <= tq (entries before ``start`` excluded)."""
        t0 = self.t0
        n = len(t0)
        k = self._hint
        if self.start <= k < n and t0[k] <= tq and (k + 1 == n or t0[k + 1] > tq):
            return k
        if self.start <= k + 1 < n and t0[k + 1] <= tq and (k + 2 == n or t0[k + 2] > tq):
            self._hint = k + 1
            return k + 1
        k = bisect_right(t0, tq, self.start, n) - 1
        self._hint = max(k, self.start)
        return k

    def at(self, tq: float) -> np.ndarray | None:
        """The signal at ``tq``; ``None`` before the history starts."""
        ts = tq + max(self.ttol, 4.5e-16 * abs(tq))   # selects the entry; tq interpolates
        if len(self.t0) <= self.start or ts < self.t0[self.start]:
            if len(self.t0) > self.start and ts < self.t0[self.start] and self.start > 0:
                raise LookupError(f"history read at t = {tq:.12g}, older than the kept "
                                  f"window (max delay {self.max_delay})")
            return None
        k = self._find(ts)
        row = self.vals[k]
        if self.pc:
            return row[0]
        a, b = self.t0[k], self.t1[k]
        h = b - a
        if h <= 0:
            return row[3]
        s = max(0.0, (tq - a) / h)
        if s >= 1.0:
            return row[3]   # past the last segment: hold its end (callers cap steps to avoid it)
        # cubic Lagrange through s = 0, 1/3, 2/3, 1
        l0 = -4.5 * (s - 1 / 3) * (s - 2 / 3) * (s - 1)
        l1 = 13.5 * s * (s - 2 / 3) * (s - 1)
        l2 = -13.5 * s * (s - 1 / 3) * (s - 1)
        l3 = 4.5 * s * (s - 1 / 3) * (s - 2 / 3)
        return l0 * row[0] + l1 * row[1] + l2 * row[2] + l3 * row[3]

    def __len__(self) -> int:
        return len(self.t0) - self.start
