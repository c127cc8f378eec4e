"""What a run produces: the recorded signals, the status and the solver statistics."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from blocksim.engine.errors import SimulationError


@dataclass
class Stats:
    steps: int = 0
    rhs_evaluations: int = 0
    output_passes: int = 0
    events: int = 0
    restarts: int = 0          # solver re-initialised after a discontinuity (critical event)
    continuations: int = 0     # solver continued past a harmless event
    zero_crossings: int = 0
    breakpoints: int = 0
    root_find_evaluations: int = 0
    jacobians: int = 0         # Jacobians evaluated (the implicit methods, by differences)
    lu_decompositions: int = 0  # Newton matrices factorised (the implicit methods)
    method_switches: int = 0   # the automatic method (auto) changing non-stiff <-> stiff
    recorded_samples: int = 0
    wall_time: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Result:
    """What a run produced. Indexing by a recorded name gives its array."""

    t: np.ndarray
    signals: dict[str, np.ndarray]
    stats: Stats
    status: str = "ok"                     # ok | failed | interrupted
    error: SimulationError | None = None
    t_end: float = 0.0
    solver: dict[str, Any] = field(default_factory=dict)
    context: dict[str, Any] = field(default_factory=dict)
    #: a recording streamed to disk (engine/run/recording.py's Stream): then ``t`` and the
    #: signals are read-only memory maps of its files, read as they are used
    stream: Any = None
    #: the run's last state: ``x``, ``z`` and the signal vector ``signals`` at ``t_end``
    #: (an operating point for engine/analysis: held outputs as the run left them)
    final: dict[str, np.ndarray] | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        return self.signals[name]

    def keys(self):
        return self.signals.keys()

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def raise_for_status(self) -> "Result":
        if self.error is not None:
            raise self.error
        return self
