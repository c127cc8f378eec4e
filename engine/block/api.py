"""The block API: what a block declares and what it computes.

A block is a class. Its instance is made once, when a diagram is compiled, from the block's
validated parameter values; in :meth:`Block.setup` it *declares* its ports (with sizes and, per
output, the inputs it depends on directly), event ports, and whether it depends on time. After
the compile step has resolved every port size (``self.sizes``), the engine asks it for its
initial continuous and discrete state and its number of zero-crossing surfaces.

Everything a block computes is a **pure function** of ``(t, x, z, u, p)``:

- ``t``: time (float);
- ``x``: this block's continuous state (1-D float array, possibly empty), ``z``: its discrete
  state (1-D float array, possibly empty; modes of zero crossings live here too);
- ``u``: a tuple with one 1-D float array per input port, in declaration order;
- ``p``: the block's parameters, a named tuple (``p.gain``); numeric parameters are runtime
  values, so a sweep can change them without recompiling.

A block keeps no run state: no clock, buffer, solver, file or plot. The engine keeps time,
states, delay histories and clock counters in a separate run state, so one compiled diagram
can be run many times, and in parallel.

Callbacks (override those that apply; all are pure):

``outputs(t, x, z, u, p) -> sequence of arrays``
    One array per output port, each of the port's size.
``derivatives(t, x, z, u, p) -> array``
    dx/dt, same size as ``x``. Only for blocks with continuous state.
``update(t, x, z, u, p, fired) -> (x, z)``
    At an activation: the new states. ``fired`` is a tuple of booleans, one per event input
    (empty when the block inherits its activation). A change of ``x`` is a state jump (an
    integrator reset).
``zero_crossings(t, x, z, u, p) -> array``
    The block's ``n_zero_crossings`` surfaces; the engine locates their roots.
``select_modes(t, x, z, u, p, crossed) -> z``
    Choose the modes (stored in ``z``) from the current signals. ``crossed`` is ``None`` at the
    start and after events, otherwise an int array (+1 rising, -1 falling, 0 none) per surface.
``outputs`` of a block with ``history_inputs`` gets one more argument, ``hist``: a tuple of
    history readers (``hist[0].at(t_query)``), one per declared history input.

Event sources declare ``schedule(p) -> list of (event output index, period, offset)``: the
engine fires output ``i`` at ``offset + k * period`` for integer ``k >= 0``.

For the compiled engine a block also returns, from ``kernel()``, numba kernels of the same
callbacks on flat arrays (the protocol is in :mod:`engine.kernels`).
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar, Sequence

import numpy as np

REQUIRED = type("REQUIRED", (), {"__repr__": lambda self: "REQUIRED"})()
ALL = None  # ``depends_on=ALL``: the output depends directly on every input (the default)

#: parameter kinds; the first three are *runtime* values (floats / arrays in ``p``), the others
#: fix the structure of the block (a change means a new compile).
NUMERIC_KINDS = ("float", "vector", "matrix")
STRUCTURAL_KINDS = ("int", "bool", "str", "choice", "expr", "list")


@dataclass(frozen=True)
class Param:
    """A declared parameter.

    ``kind``: ``float`` (a number), ``vector`` (a number or a list of numbers, as a 1-D array),
    ``matrix`` (a list of lists, 2-D array), ``int``, ``bool``, ``str``, ``choice`` (one of
    ``choices``), ``expr`` (an expression text compiled by the block), ``list`` (a list of
    texts or numbers, structural). ``min``/``max`` bound every element; ``strict`` makes the
    bounds exclusive (``min=0, strict=True`` means "> 0").
    """

    name: str
    kind: str = "float"
    default: Any = REQUIRED
    doc: str = ""
    min: float | None = None
    max: float | None = None
    strict: bool = False
    choices: tuple = ()
    unit: str = ""
    #: refuse ±inf (NaN is always refused); limits that may be infinite set this False
    finite: bool = True

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def runtime(self) -> bool:
        return self.kind in NUMERIC_KINDS

    def bounds_text(self) -> str:
        lo = "" if self.min is None else (">" if self.strict else ">=") + f" {self.min:g}"
        hi = "" if self.max is None else ("<" if self.strict else "<=") + f" {self.max:g}"
        return " and ".join(b for b in (lo, hi) if b)

    def check_value(self, value) -> str | None:
        """Return an error text if ``value`` (already converted) is out of range, else None."""
        if self.kind == "choice":
            if value not in self.choices:
                return (f"must be one of {', '.join(repr(c) for c in self.choices)}, "
                        f"got {value!r}")
            return None
        if self.kind not in NUMERIC_KINDS + ("int",):
            return None
        arr = np.asarray(value, dtype=float)
        if np.any(np.isnan(arr)):
            return f"must be a number, got {_fmt(value)}"
        if self.finite and np.any(np.isinf(arr)):
            return f"must be finite, got {_fmt(value)} (a value beyond 1.8e308 overflows)"
        if self.min is not None:
            bad = arr <= self.min if self.strict else arr < self.min
            if np.any(bad):
                return f"must be {self.bounds_text()}, got {_fmt(value)}"
        if self.max is not None:
            bad = arr >= self.max if self.strict else arr > self.max
            if np.any(bad):
                return f"must be {self.bounds_text()}, got {_fmt(value)}"
        return None


def _fmt(v) -> str:
    if isinstance(v, np.ndarray):
        return np.array2string(v, precision=6, separator=", ")
    if isinstance(v, float):
        return f"{v:g}"
    return repr(v)


#: size of a port: an int, ``None`` (inherited: from the source for an input; for an output,
#: the common size of the block's inherited inputs), the name of an input port (same size),
#: or a callable ``sizes -> int | None`` of the sizes known so far.
SizeSpec = "int | None | str | Callable[[dict], int | None]"


@dataclass(frozen=True)
class InputPort:
    name: str
    size: Any = None
    doc: str = ""


@dataclass(frozen=True)
class OutputPort:
    name: str
    size: Any = None
    depends_on: tuple[str, ...] | None = ALL
    doc: str = ""
    unit: str = ""


@dataclass(frozen=True)
class HistoryReader:  # pragma: no cover - protocol documentation only
    """What a block with ``history_inputs`` receives: ``at(t_query) -> array``."""

    def at(self, t_query: float) -> np.ndarray: ...


class Block:
    """Base class of every block. See the module docstring for the contract."""

    #: the name used as ``type:`` in a diagram
    type_name: ClassVar[str] = ""
    #: palette section (sources, math, nonlinear, continuous, discrete, delay, sinks, ...)
    category: ClassVar[str] = "misc"
    #: the Xcos block this one mirrors, if any
    xcos: ClassVar[str] = ""
    parameters: ClassVar[tuple[Param, ...]] = ()

    def __init__(self, name: str, params: Any, context: dict | None = None):
        self.name = name
        self.params = params
        #: the diagram's evaluated context (read-only), for blocks whose parameters are
        #: expressions that may use context names (expression and signal blocks)
        self.context = dict(context or {})
        self.inputs: list[InputPort] = []
        self.outputs_: list[OutputPort] = []
        self.event_inputs: list[str] = []
        self.event_outputs: list[str] = []
        #: outputs depend on ``t`` explicitly (sources, delays): the block is always active
        self.time_dependent: bool = False
        #: outputs change only at the block's own scheduled events (step, pulse): the engine
        #: computes them at the start and at those events and holds them in between, so a
        #: solver stage at the event time still sees the value before the jump
        self.holds_output: bool = False
        #: names of inputs whose past the block reads through ``hist`` (delays)
        self.history_inputs: list[str] = []
        #: the largest delay the block will ask its history for (bounds the memory), or None
        self.max_history: float | None = None
        #: the shortest delay it reads (solver steps are capped to it for continuous inputs)
        self.min_history: float | None = None
        #: filled in by the compile step: every port's resolved size
        self.sizes: dict[str, int] = {}
        self.setup(params)

    # -- declaration ----------------------------------------------------------------------
    def setup(self, p) -> None:
        """Declare ports and flags. Called once with the validated parameters."""

    def add_input(self, name: str, size=None, doc: str = "") -> None:
        self.inputs.append(InputPort(name, size, doc))

    def add_output(self, name: str, size=None, depends_on: Sequence[str] | None = ALL,
                   doc: str = "", unit: str = "") -> None:
        dep = None if depends_on is None else tuple(depends_on)
        self.outputs_.append(OutputPort(name, size, dep, doc, unit))

    def add_event_input(self, name: str = "in") -> None:
        self.event_inputs.append(name)

    def add_event_output(self, name: str = "out") -> None:
        self.event_outputs.append(name)

    # -- after sizes are resolved ---------------------------------------------------------
    def check_sizes(self) -> str | None:
        """Return a message if the resolved sizes are inconsistent (default: the inherited
        inputs must all have one size, or size 1 to be broadcast)."""
        inherited = [i.name for i in self.inputs if i.size is None]
        sizes = {self.sizes[n] for n in inherited} - {1}
        if len(sizes) > 1:
            desc = ", ".join(f"{n}: {self.sizes[n]}" for n in inherited)
            return f"inputs must have the same size (or size 1), got {desc}"
        return None

    def initial_continuous_state(self, p) -> np.ndarray:
        return np.zeros(0)

    def initial_discrete_state(self, p) -> np.ndarray:
        return np.zeros(0)

    def initial_outputs(self, p) -> list[np.ndarray] | None:
        """Outputs held by an event-driven block before its first activation (default 0)."""
        return None

    @property
    def n_zero_crossings(self) -> int:
        return 0

    # -- pure computations ----------------------------------------------------------------
    def outputs(self, t, x, z, u, p):
        return ()

    def derivatives(self, t, x, z, u, p):
        return np.zeros(0)

    def update(self, t, x, z, u, p, fired):
        return x, z

    def zero_crossings(self, t, x, z, u, p):
        return np.zeros(0)

    def select_modes(self, t, x, z, u, p, crossed):
        return z

    def schedule(self, p) -> list[tuple[int, float, float]]:
        return []

    # -- the compiled engine (engine/kernels.py) -------------------------------------------
    def kernel(self):
        """This block's compiled kernels (:class:`engine.kernels.Kernel`), or None: then a
        diagram holding it runs on the interpreted engine. Called after sizes are resolved."""
        return None

    def kernel_params(self, p) -> np.ndarray:
        """The flat float64 parameter array the kernels read (default: the runtime
        parameters flattened in declaration order; see engine/kernels.py)."""
        from blocksim.engine.block.kernels import flatten_params
        return flatten_params(self)

    # -- introspection --------------------------------------------------------------------
    @property
    def has_update(self) -> bool:
        return type(self).update is not Block.update

    def out_index(self, name: str) -> int:
        for i, o in enumerate(self.outputs_):
            if o.name == name:
                return i
        raise KeyError(name)

    def in_index(self, name: str) -> int:
        for i, o in enumerate(self.inputs):
            if o.name == name:
                return i
        raise KeyError(name)

    @classmethod
    def param(cls, name: str) -> Param | None:
        for q in cls.parameters:
            if q.name == name:
                return q
        return None

    @classmethod
    def summary(cls) -> str:
        doc = (cls.__doc__ or "").strip().splitlines()
        return doc[0] if doc else ""


# ---- parameter values ------------------------------------------------------------------
_PARAM_TYPES: dict[tuple, type] = {}


def params_type(block_cls: type[Block]) -> type:
    """The named-tuple type holding one block type's parameter values."""
    names = tuple(q.name for q in block_cls.parameters)
    key = (block_cls, names)
    t = _PARAM_TYPES.get(key)
    if t is None:
        # registered under a unique module-level name so that instances pickle (sweeps send
        # compiled models to worker processes)
        tname = "_P_" + "".join(c if c.isalnum() else "_" for c in
                                f"{block_cls.__module__}_{block_cls.__qualname__}")
        t = collections.namedtuple(tname, names)
        t.__module__ = __name__
        globals()[tname] = t
        _PARAM_TYPES[key] = t
    return t


def make_params(block_cls: type[Block], values: dict[str, Any]):
    """Build the parameter tuple of ``block_cls`` from already-converted ``values``."""
    return params_type(block_cls)(**{q.name: values[q.name] for q in block_cls.parameters})


def convert_param(q: Param, value: Any) -> Any:
    """Convert a raw (already evaluated) value to the kind ``q`` declares; raise ValueError."""
    k = q.kind
    if k == "float":
        if isinstance(value, (list, tuple, np.ndarray)) and np.size(value) == 1:
            value = np.asarray(value, dtype=float).reshape(-1)[0]
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                              np.integer)):
            raise ValueError(f"must be a number, got {value!r}")
        return float(value)
    if k == "vector":
        if isinstance(value, bool):
            raise ValueError(f"must be a number or a list of numbers, got {value!r}")
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"must be a number or a list of numbers, got {value!r}") from None
        if arr.ndim > 1:
            raise ValueError(f"must be a number or a flat list of numbers, got {value!r}")
        return arr.reshape(-1)
    if k == "matrix":
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"must be a matrix (a list of rows), got {value!r}") from None
        if arr.ndim == 0:
            arr = arr.reshape(1, 1)
        elif arr.ndim == 1:
            arr = arr.reshape(1, -1)
        elif arr.ndim > 2:
            raise ValueError(f"must be a matrix (a list of rows), got {value!r}")
        return arr
    if k == "int":
        if isinstance(value, bool):
            raise ValueError(f"must be an integer, got {value!r}")
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        if not isinstance(value, (int, np.integer)):
            raise ValueError(f"must be an integer, got {value!r}")
        return int(value)
    if k == "bool":
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        if isinstance(value, (int, float)) and value in (0, 1):
            return bool(value)
        if isinstance(value, str) and value.lower() in ("on", "off", "yes", "no", "true",
                                                         "false"):
            return value.lower() in ("on", "yes", "true")
        raise ValueError(f"must be true/false (or 1/0), got {value!r}")
    if k in ("str", "expr"):
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise ValueError(f"must be text, got {value!r}")
        return str(value)
    if k == "choice":
        return value if not isinstance(value, float) or not value.is_integer() else int(value)
    if k == "list":
        if not isinstance(value, (list, tuple)):
            value = [value]
        return tuple(value)
    return value


def fit(v, n: int) -> np.ndarray:
    """``v`` as a 1-D float array of size ``n`` (a scalar or size-1 value is repeated).

    The cheap path for the common case (already the right shape) matters: blocks call this
    in every evaluation, and ``np.broadcast_to`` costs microseconds.
    """
    if type(v) is np.ndarray and v.shape == (n,):
        return v
    if type(v) is float or type(v) is np.float64:
        return np.array((v,)) if n == 1 else np.full(n, v)
    a = np.asarray(v, dtype=float)
    if a.shape == (n,):
        return a
    return np.broadcast_to(a.reshape(-1) if a.size == 1 else a, (n,))
