"""Recording: an observer of a run, outside the engine's logic.

Modes (the diagram's ``record:`` section):

- default: a sample after every accepted solver step and after every event (post-event
  values), plus the start and the final time;
- ``every: h``: samples on the grid ``start + k*h`` (integer ``k``), read from the solver's
  dense output, so recording does not change the steps the solver takes; a grid point that is
  also an event time gets the post-event value;
- ``on: clock``: a sample at each tick of that clock, taken after the event's outputs are
  computed and before the state updates (what Xcos's TOWS_c on that clock sees);
  ``on: [clk1, clk2]`` or signals of their own clock (``{from: a.y, on: clk2}``): a sample at
  each tick of any of them; a signal with its own clock is NaN at the others' ticks
  (:meth:`Recorder.by_clock`), as each Xcos TOWS_c keeps its own clock's samples.

``decimate: N`` keeps one sample in N (of whichever mode).
"""
from __future__ import annotations

import numpy as np


class Recorder:
    def __init__(self, model, start_time: float):
        self.specs = model.record
        rm = model.record_mode
        self.every = rm.get("every")
        self.on = rm.get("on")
        self.mode = "on" if self.on is not None else ("every" if self.every else "steps")
        self.on_all = tuple(rm.get("on_all") or ((tuple(self.on),) if self.on is not None
                                                  else ()))
        self._model = model
        self.decimate = int(rm.get("decimate", 1))
        self.t0 = start_time
        idx = []
        for s in self.specs:
            idx.extend(range(s.sl.start, s.sl.stop))
        self.index = np.array(idx, dtype=np.intp)

    @property
    def active(self) -> bool:
        return bool(self.specs)

    def clock_capacity(self, t0: float, tf: float) -> int:
        """How many ticks the recording clocks have over [t0, tf] (an upper bound)."""
        n = 0
        for b, eo in self.on_all:
            cb = self._model.blocks[b]
            for k, period, offset in cb.block.schedule(cb.params):
                if k == eo:
                    n += int((tf - t0) / period) + 4 if np.isfinite(period) and period > 0 \
                        else 4
        return max(n, 16)

    def by_clock(self, t: np.ndarray, out: dict) -> dict:
        """Each signal with a clock of its own keeps the rows of that clock's ticks; NaN at
        the ticks of the other recording clocks."""
        specs = [s for s in self.specs if getattr(s, "on", None) is not None]
        if not specs or len(self.on_all) < 2:
            return out
        ttol = float(self._model.solver.get("time_tolerance") or 1e-10)
        fired = {}
        for b, eo in {s.on for s in specs}:
            cb = self._model.blocks[b]
            mask = np.zeros(t.size, dtype=bool)
            for k, period, offset in cb.block.schedule(cb.params):
                if k != eo:
                    continue
                if np.isfinite(period):
                    n = np.round((t - offset) / period)
                    mask |= (n >= 0) & (np.abs(offset + n * period - t) <= ttol)
                else:
                    mask |= np.abs(t - offset) <= ttol
            fired[(b, eo)] = mask
        out = dict(out)
        for s in specs:
            a = np.array(out[s.name], dtype=float)
            a[~fired[s.on]] = np.nan
            out[s.name] = a
        return out

    # -- results --------------------------------------------------------------------------
    def arrays(self) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        t = np.array(self.times, dtype=float)
        data = np.array(self.rows, dtype=float).reshape(len(self.times), len(self.index))
        out = {}
        col = 0
        for s in self.specs:
            block = data[:, col:col + s.size]
            out[s.name] = block[:, 0].copy() if s.size == 1 else block.copy()
            col += s.size
        return t, out

