"""Errors that reach the user.

Every problem a user can cause is reported as a :class:`Problem` naming the file, the line, the
block and the port it concerns. Validation collects all problems of a diagram and raises one
:class:`DiagramError` holding them; the CLI prints them one per line and exits non-zero, without
a traceback.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Where:
    """A place in a diagram file."""

    file: str | None = None
    line: int | None = None
    block: str | None = None
    port: str | None = None

    def prefix(self) -> str:
        loc = ""
        if self.file:
            loc = self.file
            if self.line:
                loc += f":{self.line}"
            loc += ": "
        what = ""
        if self.block:
            what = f"block '{self.block}'"
            if self.port:
                what += f", port '{self.port}'"
            what += ": "
        elif self.port:
            what = f"port '{self.port}': "
        return loc + what


@dataclass(frozen=True)
class Problem:
    where: Where
    message: str

    def __str__(self) -> str:
        return self.where.prefix() + self.message


class BlocksimError(Exception):
    """Base of every error blocksim reports to a user (printed without traceback)."""


class DiagramError(BlocksimError):
    """One or more problems found in a diagram before it runs."""

    def __init__(self, problems: list[Problem] | Problem):
        if isinstance(problems, Problem):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


class ExpressionError(BlocksimError):
    """A malformed or unsafe expression (raised by :mod:`engine.expr`)."""


class SimulationError(BlocksimError):
    """A run that could not go on (non-finite value, solver failure).

    ``time`` is the simulation time, ``block``/``port`` the first block (in the compiled order)
    whose output went bad, when known.
    """

    def __init__(self, message: str, time: float | None = None, block: str | None = None,
                 port: str | None = None):
        self.time = time
        self.block = block
        self.port = port
        parts = []
        if time is not None:
            parts.append(f"t = {time:.12g}")
        if block is not None:
            parts.append(f"block '{block}'" + (f", port '{port}'" if port else ""))
        prefix = ": ".join(parts)
        super().__init__((prefix + ": " if prefix else "") + message)


@dataclass
class ProblemList:
    """Collects problems during validation; raise them all at once."""

    problems: list[Problem] = field(default_factory=list)

    def add(self, where: Where, message: str) -> None:
        self.problems.append(Problem(where, message))

    def raise_if_any(self) -> None:
        if self.problems:
            raise DiagramError(self.problems)

    def __bool__(self) -> bool:
        return bool(self.problems)


class ParameterError(BlocksimError):
    """Raised by a block's ``setup`` when a parameter value is wrong for it.

    The compile step turns it into a problem pointing at the parameter's line.
    """

    def __init__(self, param: str | None, message: str):
        self.param = param
        super().__init__(message)


class StiffnessWarning(UserWarning):
    """A run on an explicit method that keeps meeting its stability boundary (a stiff
    problem): the message names the estimate and the methods that suit it."""


# ---- how a command was stopped ----------------------------------------------------------------
#: the signal that stopped the current command (SIGTERM, SIGHUP), None for Ctrl-C; set by the
#: command line's handler, read for the exit code
STOP_SIGNAL: list = [None]


def interrupted_exit_code() -> int:
    """130 after Ctrl-C, 128 + the signal's number after SIGTERM (143) or SIGHUP (129)."""
    return 128 + STOP_SIGNAL[0] if STOP_SIGNAL[0] else 130
