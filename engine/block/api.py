"""The block API: what a block declares and what it computes, written once.

A block is a class. Its instance is made once, when a diagram is compiled, from the block's
validated parameter values; in :meth:`Block.setup` it *declares* its ports (with sizes and, per
output, the inputs it depends on directly), event ports, and whether it depends on time. After
the compile step has resolved every port size (``self.sizes``), the engine asks it for its
initial continuous and discrete state, its number of zero-crossing surfaces, and the numbers
its compute functions read (:meth:`Block.derived`).

What a block computes it writes **once**, as static methods in numba's nopython subset
(plain Python on numbers and 1-D arrays, ``math`` and the numpy functions numba supports):
the compiled engine compiles them with numba and fuses them into one kernel, the interpreted
engine calls the very same functions as Python (a traceback points into the block's own
code, and pdb works there). Each one computes **into** its last arguments, as Drake's
``DoCalc...`` do, and reads nothing else:

``outputs(t, x, z, u, p, y)``
    write every output port: ``y.q[0] = x[0]``; ``y.y[i] = ...`` for ``i in
    range(y.y.size)``. With ``history_inputs`` two more arguments come last, ``H`` and
    ``lines``: the block reads the past with ``history_at(H, lines[k], t_query, out)``.
    With ``outputs_take_fired = True`` one more comes last, ``fired``: which event inputs
    fired in this event (a tuple of booleans; all False when the outputs are computed
    outside its events), for an output that depends on it (Xcos's SELECT_m).
``state_outputs(t, x, z, p, y)`` (optional)
    write only the outputs declared with ``depends_on=()``: a block in a loop its state
    breaks (a motor driving the friction that acts on it) is called twice per pass, first for
    these, then for the rest once its inputs are known.
``derivatives(t, x, z, u, p, dx)``
    write dx/dt. With ``derivatives_use_outputs = True`` it is
    ``derivatives(t, x, z, u, p, y, dx)``: ``y`` holds the outputs just computed from the same
    ``t, x, u`` (a motor's acceleration is an output and a derivative: computed once).
``update(t, x, z, u, p, fired)``
    at an activation, change ``x`` and ``z`` in place (read what you need before you write).
    ``fired``: a tuple of booleans, one per event input (``()`` when inherited). A change of
    ``x`` is a state jump (an integrator reset).
``zero_crossings(t, x, z, u, p, g)``
    write the block's ``n_zero_crossings`` surfaces into ``g``; the engine locates their roots.
``select_modes(t, x, z, u, p, crossed, fresh)``
    choose the modes (stored in ``z``, in place). ``fresh`` is True at the start and after
    events (choose from the signals alone); otherwise ``crossed`` holds +1 (rising), -1
    (falling) or 0 per surface. It may also set ``x`` to the bound a mode holds it at (the
    integrator's limits: set exactly, not integrated onto it); the engine restarts the solver
    after a mode choice, as after any state jump.
``jacobians(t, x, z, u, p, A, B, C, D)`` (optional)
    the block's exact linearization at ``(t, x, z, u)``, for ``blocksim linearize``
    (engine/analysis): ``A = d(dx/dt)/dx``, ``B = d(dx/dt)/du``, ``C = dy/dx``,
    ``D = dy/du``, written into zeroed arrays; ``u`` is the inputs stacked in port order
    (columns of B and D), ``y`` the outputs stacked in port order (rows of C and D). Read the
    modes in ``z`` as ``outputs`` does. Without it the linearization differentiates the
    block's ``outputs`` and ``derivatives`` numerically (docs/linearize.md).

The arguments:

- ``t``: time (float); ``x``, ``z``: this block's continuous and discrete state (1-D float
  arrays, possibly empty; modes of zero crossings live in ``z``);
- ``u``: the inputs, a named tuple of 1-D arrays by port name (``u.Q_ext[0]``; ``u[k]`` by
  position, ``len(u)`` for a variable number of ports); ``y``: the outputs, the same way;
- ``p``: the block's numbers, a named tuple: every ``float`` parameter (a float), ``vector``
  (a 1-D array), ``matrix`` (a 2-D array), ``int`` and ``bool`` parameter, then what
  :meth:`Block.derived` adds or replaces (limits fitted to a port's size, coefficients, a
  choice as a number). Texts (``str``, ``choice``, ``expr``, ``list``) are not in it: they fix
  the block's structure, read them in ``setup``. Floats and arrays are data of the run (a sweep
  or ``--set`` changes them without compiling again); ints and bools are constants of the
  compiled code.

Only the functions a block defines are called. A block keeps no run state: no clock, buffer,
solver, file or plot; the engine keeps time, states, delay histories and clock counters apart,
so one compiled diagram runs many times, and in parallel. Blocks whose code depends on their
parameters (an expression) return generated source from :meth:`Block.functions`.

Event outputs fire three ways (``add_event_output(name, fires=...)``; docs/semantics.md,
"Events that blocks fire"):

- ``"schedule"`` (event sources): ``schedule(p) -> list of (event output index, period,
  offset)``; the engine fires output ``i`` at ``offset + k * period`` for integer ``k >= 0``;
- ``"activation"``: at each activation of the block, within the same event (Xcos's IFTHEL_f,
  ESELECT_f, CLKSOMV_f): always, or with ``when="y"``, ``value=v`` only when the first element
  of the block's output ``y`` is ``v`` at that activation;
- ``"state"``: at the time held in the block's discrete state ``z[state]`` (``inf``: none),
  which its ``update`` or ``select_modes`` sets (Xcos's event delays and zero-crossing
  events: a block's flag 3); the engine sets it back to ``inf`` when the event fires.

``engine.testing`` calls the functions of one block without a simulator (both ways).
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass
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
        if type(value) in (float, int):     # (a scalar: the same tests without numpy, which
            return self._check_scalar(value)  # cost a study's rebinding 25 us a value)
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

    def _check_scalar(self, value) -> str | None:
        v = float(value)
        if math.isnan(v):
            return f"must be a number, got {_fmt(value)}"
        if self.finite and math.isinf(v):
            return f"must be finite, got {_fmt(value)} (a value beyond 1.8e308 overflows)"
        if self.min is not None and (v <= self.min if self.strict else v < self.min):
            return f"must be {self.bounds_text()}, got {_fmt(value)}"
        if self.max is not None and (v >= self.max if self.strict else v > self.max):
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
class EventOutput:
    """How an event output fires (:meth:`Block.add_event_output`): ``fires`` is
    ``"schedule"``, ``"activation"`` (with ``when``/``value``: only when that output's first
    element equals ``value``) or ``"state"`` (at the time in ``z[state]``)."""

    name: str
    fires: str = "schedule"
    when: str | None = None
    value: float = 1.0
    state: int = -1


FIRES = ("schedule", "activation", "state")


@dataclass(frozen=True)
class OutputPort:
    name: str
    size: Any = None
    depends_on: tuple[str, ...] | None = ALL
    doc: str = ""
    unit: str = ""
    #: a matrix output: (rows, cols), or a callable ``shapes -> (rows, cols) | None`` of the
    #: inputs' shapes known so far; its size is then rows * cols (None: a column, or the
    #: shape of the inherited input it follows)
    shape: Any = None


FUNCTION_NAMES = ("outputs", "state_outputs", "derivatives", "update", "zero_crossings",
                  "select_modes")


@dataclass(frozen=True)
class Functions:
    """A block instance's compute functions (None: the block has no such part). With
    ``source`` (generated code), the fields hold the *names* of functions defined in it."""

    outputs: Callable | str | None = None
    state_outputs: Callable | str | None = None
    derivatives: Callable | str | None = None
    update: Callable | str | None = None
    zero_crossings: Callable | str | None = None
    select_modes: Callable | str | None = None
    #: the exact Jacobians (not called by a run: engine/analysis reads them)
    jacobians: Callable | str | None = None
    derivatives_use_outputs: bool = False
    source: str = ""


class Block:
    """Base class of every block. See the module docstring for the contract."""

    #: the name used as ``type:`` in a diagram
    type_name: ClassVar[str] = ""
    #: palette section (sources, math, nonlinear, continuous, discrete, delay, sinks, ...)
    category: ClassVar[str] = "misc"
    #: the Xcos block this one mirrors, if any
    xcos: ClassVar[str] = ""
    parameters: ClassVar[tuple[Param, ...]] = ()
    #: outputs whose direct feedthrough depends on the parameters, with the rule in words
    #: (``{"y": "direct feedthrough only if D has a nonzero entry"}``): the listings
    #: (``blocksim blocks``, docs/blocks.md) print it instead of what one example shows
    feedthrough_rules: ClassVar[dict[str, str]] = {}
    #: the parameter holding the period the block assumes between activations of its first
    #: event input (a discrete PID's ``Ts``): the compile step warns when the clock driving
    #: that input ticks at another period
    sample_time_param: ClassVar[str] = ""
    #: parameter values the listings build the block with, for required parameters or
    #: where the defaults alone do not make a valid block
    doc_example: ClassVar[dict[str, Any]] = {}
    #: why the compiled engine cannot run the block, if it cannot, completing "it ..." (its
    #: functions allocate arrays, which the compiled engine's code refuses): such a diagram
    #: runs interpreted on the ``auto`` engine and is an input error for ``--engine
    #: compiled`` (engine/native/codegen.py)
    interpreted_only: ClassVar[str] = ""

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
        #: how each event output fires, by name (the ones not listed: ``schedule``)
        self.event_output_kinds: dict[str, EventOutput] = {}
        #: outputs depend on ``t`` explicitly (sources, delays): the block is always active
        self.time_dependent: bool = False
        #: outputs are a function of ``t`` and the parameters alone (no input, no state, no
        #: randomness, no zero crossing, no event input: a sine, a signal expression): a pass
        #: that asks again at a time the block was last computed at (the RK4's middle stages
        #: share t + h/2, an event's pass and the next stage share t) reuses its outputs,
        #: bit for bit the same (docs/semantics.md, "Pure functions of time")
        self.pure_time: bool = False
        #: outputs change only at the block's own scheduled events (step, pulse): the engine
        #: computes them at the start and at those events and holds them in between, so a
        #: solver stage at the event time still sees the value before the jump
        self.holds_output: bool = False
        #: its event inputs may be left unconnected (an event union: one never fires)
        self.event_inputs_optional: bool = False
        #: its own event outputs activate it too (an event delay that re-arms itself at its
        #: own event: Xcos's CLOCK_f, an EVTDLY_f fed back to itself)
        self.activates_itself: bool = False
        #: names of inputs whose past the block reads through ``hist`` (delays)
        self.history_inputs: list[str] = []
        #: the largest delay the block will ask its history for (bounds the memory), or None
        self.max_history: float | None = None
        #: the shortest delay it reads (solver steps are capped to it for continuous inputs)
        self.min_history: float | None = None
        #: filled in by the compile step: every port's resolved size
        self.sizes: dict[str, int] = {}
        #: filled in by the compile step: every port's (rows, cols); a vector is a column
        self.shapes: dict[str, tuple[int, int]] = {}
        self.setup(params)

    # -- declaration ----------------------------------------------------------------------
    def setup(self, p) -> None:
        """Declare ports and flags. Called once with the validated parameters."""

    def add_input(self, name: str, size=None, doc: str = "") -> None:
        self.inputs.append(InputPort(name, size, doc))

    def add_output(self, name: str, size=None, depends_on: Sequence[str] | None = ALL,
                   doc: str = "", unit: str = "", shape=None) -> None:
        """``shape``: for a matrix output, (rows, cols) or a callable of the inputs' shapes
        (``{"u": (2, 3)}``) giving them; the data is stored column by column, as Xcos's."""
        dep = None if depends_on is None else tuple(depends_on)
        self.outputs_.append(OutputPort(name, size, dep, doc, unit, shape))

    def add_event_input(self, name: str = "in") -> None:
        self.event_inputs.append(name)

    def add_event_output(self, name: str = "out", fires: str = "schedule",
                         when: str | None = None, value: float = 1.0,
                         state: int | None = None) -> None:
        """Declare an event output. ``fires``: ``"schedule"`` (the ticks of
        :meth:`schedule`), ``"activation"`` (at the block's activations; with ``when``, only
        those where output ``when``'s first element equals ``value``) or ``"state"`` (at the
        time held in the discrete state ``z[state]``, ``inf`` for none)."""
        if fires not in FIRES:
            raise ValueError(f"fires must be one of {', '.join(FIRES)}, got {fires!r}")
        if fires == "state" and (state is None or int(state) < 0):
            raise ValueError("an event output that fires at a state's time needs state=<index>")
        if when is not None and fires != "activation":
            raise ValueError("when= applies to fires='activation'")
        self.event_outputs.append(name)
        if fires != "schedule":
            self.event_output_kinds[name] = EventOutput(
                name, fires, when, float(value), -1 if state is None else int(state))

    def event_output_kind(self, k: int) -> EventOutput:
        """How event output number ``k`` fires."""
        name = self.event_outputs[k]
        return self.event_output_kinds.get(name) or EventOutput(name)

    def final_time(self, p) -> float | None:
        """A time at which the run ends (Xcos's END_c), or None. The run ends at the
        earliest of the diagram's final time and its blocks' final times."""
        return None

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

    # -- the compute functions (static, numba's subset; see the module docstring) -----------
    #: ``derivatives`` takes the block's outputs: ``derivatives(t, x, z, u, p, y, dx)``
    derivatives_use_outputs: ClassVar[bool] = False
    #: ``outputs`` takes which event inputs fired: ``outputs(t, x, z, u, p, y, fired)``
    outputs_take_fired: ClassVar[bool] = False

    @staticmethod
    def outputs(t, x, z, u, p, y):
        pass

    @staticmethod
    def state_outputs(t, x, z, p, y):
        pass

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        pass

    @staticmethod
    def update(t, x, z, u, p, fired):
        pass

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        pass

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        pass

    @staticmethod
    def jacobians(t, x, z, u, p, A, B, C, D):
        pass

    def schedule(self, p) -> list[tuple[int, float, float]]:
        return []

    def derived(self, p) -> dict[str, Any]:
        """Numbers the compute functions read besides the declared parameters, by name, from
        the parameter values and the resolved sizes (``self.sizes``): a float, an array of
        floats, an int or a bool. An entry with a parameter's name replaces it (``upper``
        fitted to the port size). Called once per run, in Python."""
        return {}

    def functions(self) -> "Functions":
        """The compute functions of this instance: by default the class's static methods
        that it overrides. A block whose code depends on its parameters returns generated
        source instead (``Functions(source=..., outputs="name", ...)``)."""
        cls = type(self)
        return Functions(**{f: (getattr(cls, f) if getattr(cls, f) is not getattr(Block, f)
                                else None) for f in FUNCTION_NAMES},
                         jacobians=(cls.jacobians if cls.jacobians is not Block.jacobians
                                    else None),
                         derivatives_use_outputs=cls.derivatives_use_outputs)

    # -- introspection --------------------------------------------------------------------
    @property
    def has_update(self) -> bool:
        return self.functions().update is not None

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
        if arr.size == 0:
            raise ValueError("must be a number or a list of at least one number, got []")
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
