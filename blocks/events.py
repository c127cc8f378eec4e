"""Events: if-then-else and select on events, event union, frequency division, event delays,
zero-crossing events and the end of a run (Xcos's Events palette).

These blocks fire event outputs themselves (docs/semantics.md, "Events that blocks fire"):
at their own activation, within the same event (``fires="activation"``: if-then-else,
select, union, frequency division), or at a time they keep in a discrete state
(``fires="state"``: the delays and the zero-crossing events).
"""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError


class IfThenElse(Block):
    """If-then-else on events: at each activation, fires ``then`` or ``else``.

    Equation: at each activation, branch = 1 if u > 0, else 2; event output ``then`` fires
    when branch = 1, ``else`` when branch = 2, within the same event: the blocks they activate
    compute at this instant, after this block (docs/semantics.md, "Events that blocks
    fire").
    Inputs: u (size 1). Outputs: branch (1 or 2, the branch taken at the last activation; 0
    before the first).
    Parameters: inherit (false: activated by its event input ``in``; true: no event input,
    activated when the blocks driving u are, as Xcos's "Inherit").
    Events: event input ``in`` (unless inherit); event outputs ``then``, ``else``.
    Xcos: IFTHEL_f (its "Inherit" is 1 for no, 0 for yes). Its zero-crossing option matters
    only for an IFTHEL_f active in continuous time, which blocksim does not take: an
    inherited if-then-else must be driven by event-activated blocks (the compile step says
    so otherwise).
    """

    type_name = "if_then_else"
    category = "events"
    xcos = "IFTHEL_f"
    parameters = (Param("inherit", "bool", False, "no event input: activated with the blocks "
                                                  "driving u"),)

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("branch", size=1)
        if not p.inherit:
            self.add_event_input("in")
        self.add_event_output("then", fires="activation", when="branch", value=1.0)
        self.add_event_output("else", fires="activation", when="branch", value=2.0)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.branch[0] = 1.0 if u.u[0] > 0.0 else 2.0


class EventSelect(Block):
    """Event select: at each activation, fires the event output numbered by its input.

    Equation: at each activation, branch = min(max(trunc(u), 1), n) (u truncated toward
    zero); event output ``out<branch>`` fires, within the same event.
    Inputs: u (size 1). Outputs: branch (1..n; 0 before the first activation).
    Parameters: n (number of event outputs, >= 1), inherit (as ``if_then_else``).
    Events: event input ``in`` (unless inherit); event outputs ``out1`` ... ``out<n>``.
    Xcos: ESELECT_f (same rule: its input converted to an integer and clamped to 1..n).
    """

    type_name = "event_select"
    category = "events"
    xcos = "ESELECT_f"
    parameters = (
        Param("n", "int", 2, "number of event outputs", min=1, max=62),
        Param("inherit", "bool", False, "no event input: activated with the blocks driving u"),
    )

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("branch", size=1)
        if not p.inherit:
            self.add_event_input("in")
        for k in range(p.n):
            self.add_event_output(f"out{k + 1}", fires="activation", when="branch",
                                  value=float(k + 1))

    @staticmethod
    def outputs(t, x, z, u, p, y):
        v = u.u[0]
        k = float(int(v)) if v == v and abs(v) < 1e18 else 1.0
        y.branch[0] = min(max(k, 1.0), float(p.n))


class EventUnion(Block):
    """Event union: fires its event output whenever any event input is activated.

    Equation: out fires at every activation of in1 ... in<n> (once per instant, however
    many of them fire together), within the same event.
    Inputs/outputs: none. Parameters: n (number of event inputs, >= 1).
    Events: event inputs ``in1`` ... ``in<n>`` (any may be left unconnected); event output
    ``out``.
    Xcos: CLKSOMV_f / CLKSOM_f (the same union, which Xcos's compiler also resolves into
    the activations of the blocks downstream).
    """

    type_name = "event_union"
    category = "events"
    xcos = "CLKSOMV_f"
    parameters = (Param("n", "int", 3, "number of event inputs", min=1, max=62),)

    def setup(self, p):
        for k in range(p.n):
            self.add_event_input(f"in{k + 1}")
        self.event_inputs_optional = True
        self.add_event_output("out", fires="activation")


class FreqDiv(Block):
    """Frequency division of events: fires one activation in ``ratio``.

    Equation: a counter c starts at ``phase``; at each activation the output count = c,
    ``out`` fires (within the same event) when c = 0, then c = (c + 1) mod ratio. So with
    phase 0 it fires at activations 0, ratio, 2 ratio, ...; with phase f at activations
    ratio - f, 2 ratio - f, ...
    Inputs: none. Outputs: count (the counter at the last activation).
    Parameters: ratio (>= 1), phase (0 .. ratio - 1).
    Events: event input ``in``; event output ``out``.
    Xcos: freq_div (a superblock of Modulo_Count and IFTHEL_f: the same counter, and the
    IFTHEL_f's "else" output fires when the count is 0). Xcos clamps the phase into
    0 .. ratio - 1 and a ratio below 1 to 1; blocksim refuses them.
    """

    type_name = "freq_div"
    category = "events"
    xcos = "freq_div"
    parameters = (
        Param("ratio", "int", 3, "division factor", min=1),
        Param("phase", "int", 0, "phase (0 to ratio - 1)", min=0),
    )

    def setup(self, p):
        if p.phase > p.ratio - 1:
            raise ParameterError("phase", f"must be at most ratio - 1 = {p.ratio - 1}, "
                                          f"got {p.phase}")
        self.add_output("count", size=1, depends_on=())
        self.add_event_input("in")
        self.add_event_output("out", fires="activation", when="count", value=0.0)

    def initial_discrete_state(self, p):
        return np.array([float(p.phase)])

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.count[0] = z[0]

    @staticmethod
    def update(t, x, z, u, p, fired):
        z[0] = float((int(z[0]) + 1) % p.ratio)


class EventDelay(Block):
    """Event delay: an event ``delay`` after each activation.

    Equation: an activation at t programs an event at t + delay (replacing one still
    pending); with ``counted`` and initial >= 0, the k-th activation programs it at
    initial + k delay instead (Xcos's EVTDLY_c counts its activations so that a clock made
    of it does not drift). ``initial`` >= 0 gives an event at that time as well.
    With ``repeat`` the block's own event activates it again: a clock whose ticks are
    t_(k+1) = t_k + delay, added up as Xcos's CLOCK_f does (not k delay).
    Inputs/outputs: none.
    Parameters: delay (> 0) [s], initial [s] (the time of an initial event; negative: none),
    counted, repeat.
    Events: event input ``in`` (unless repeat); event output ``out`` (fired at the time in
    the block's first discrete state).
    Xcos: EVTDLY_c (counted), EVTDLY_f (not counted), CLOCK_f (EVTDLY_f fed back: repeat).
    """

    type_name = "event_delay"
    category = "events"
    xcos = "EVTDLY_c"
    parameters = (
        Param("delay", "float", 0.1, "delay after each activation", min=0, strict=True,
              unit="s"),
        Param("initial", "float", -1.0, "time of an initial event (negative: none)", unit="s"),
        Param("counted", "bool", False, "Xcos EVTDLY_c: the k-th activation programs "
                                        "initial + k delay"),
        Param("repeat", "bool", False, "activated by its own event: a clock by accumulation"),
    )

    def setup(self, p):
        if p.repeat:
            self.activates_itself = True
        else:
            self.add_event_input("in")
        self.add_event_output("out", fires="state", state=0)

    def initial_discrete_state(self, p):
        return np.array([p.initial if p.initial >= 0.0 else math.inf, 0.0])

    @staticmethod
    def update(t, x, z, u, p, fired):
        if p.counted and p.initial >= 0.0:
            z[1] += 1.0
            z[0] = (p.initial + z[1] * p.delay - t) + t    # Xcos's evtdly4, to the bit
        else:
            z[0] = t + p.delay


class VariableEventDelay(Block):
    """Variable event delay: an event u after each activation.

    Equation: an activation at t with input u >= 0 programs an event at t + u (replacing
    one still pending); u < 0 programs nothing.
    Inputs: u (size 1, the delay). Outputs: none.
    Parameters: initial [s] (the time of an initial event; negative: none).
    Events: event input ``in``; event output ``out``.
    Xcos: EVTVARDLY (same).
    """

    type_name = "event_variable_delay"
    category = "events"
    xcos = "EVTVARDLY"
    parameters = (Param("initial", "float", -1.0, "time of an initial event (negative: none)",
                        unit="s"),)

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_event_input("in")
        self.add_event_output("out", fires="state", state=0)

    def initial_discrete_state(self, p):
        return np.array([p.initial if p.initial >= 0.0 else math.inf])

    @staticmethod
    def update(t, x, z, u, p, fired):
        if u.u[0] >= 0.0:
            z[0] = t + u.u[0]


class ZeroCrossEvent(Block):
    """Zero-crossing event: fires when its input crosses zero.

    Equation: a surface g_i = u_i per element; when one crosses zero in the chosen
    direction (located by the solver's root finding) the event output fires at that
    instant, as an event of its own after the crossing.
    Inputs: u (inherited size). Outputs: none.
    Parameters: direction (``rising``: from negative to positive, ``falling``, ``both``).
    Events: event output ``out``.
    Xcos: NEGTOPOS_f (rising), POSTONEG_f (falling), ZCROSS_f (both). Xcos counts a
    surface that is exactly 0 as positive; blocksim's crossing goes from one sign to the
    other (docs/semantics.md, "Zero crossings").
    """

    type_name = "zero_cross_event"
    category = "events"
    xcos = "ZCROSS_f"
    parameters = (Param("direction", "choice", "both", "which crossings fire",
                        choices=("rising", "falling", "both")),)

    def setup(self, p):
        self.add_input("u")
        self.add_event_output("out", fires="state", state=0)
        self._dir = {"rising": 1, "falling": -1, "both": 0}[p.direction]

    @property
    def n_zero_crossings(self):
        return self.sizes.get("u", 1)

    def derived(self, p):
        return {"dirn": self._dir}

    def initial_discrete_state(self, p):
        return np.array([math.inf])

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        for i in range(g.size):
            g[i] = u.u[i]

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if fresh:
            return
        for i in range(crossed.size):
            c = crossed[i]
            if c != 0 and (p.dirn == 0 or c == p.dirn):
                z[0] = t


class End(Block):
    """End of the run at a given time.

    Equation: the run ends at ``time`` (when that is before the diagram's final time):
    nothing at or after it is computed, as for an event at exactly the final time.
    Inputs/outputs: none. Parameters: time [s].
    Xcos: ENDBLK / END_c ("final simulation time": its event at that time stops the run;
    an event queued before it at the same instant, such as a clock's first tick there,
    still runs in Xcos and not in blocksim).
    """

    type_name = "end"
    category = "events"
    xcos = "ENDBLK"
    parameters = (Param("time", "float", doc="the time the run ends", unit="s"),)

    def final_time(self, p):
        return p.time


class EventCycle(Block):
    """Events in a cycle of n: every n-th activation's delayed event goes to ``out2``.

    Equation: a counter c starts at 0; an activation at t programs an event at t + delay on
    ``out2`` when c = n - 1, on ``out1`` otherwise, then c = (c + 1) mod n. ``all`` fires at
    every activation. With ``repeat`` the block's own events activate it: out2 ticks every
    n delay, out1 at the ticks in between, all at every tick.
    Inputs/outputs: none.
    Parameters: delay (> 0) [s], n (>= 1), initial (the time of an initial event on out2;
    negative: none), repeat.
    Events: event input ``in`` (unless repeat); event outputs ``out1``, ``out2`` (at the
    times in the block's first two discrete states) and ``all``.
    Xcos: MFCLCK_f (out1, out2; its initial event is on out2 at 0) and MCLOCK_f (MFCLCK_f
    fed back through CLKSOM_f: its outputs are out2 and all).
    """

    type_name = "event_cycle"
    category = "events"
    xcos = "MFCLCK_f"
    parameters = (
        Param("delay", "float", 0.1, "delay of each event", min=0, strict=True, unit="s"),
        Param("n", "int", 2, "cycle length", min=1),
        Param("initial", "float", 0.0, "time of an initial event on out2 (negative: none)",
              unit="s"),
        Param("repeat", "bool", False, "activated by its own events"),
    )

    def setup(self, p):
        if p.repeat:
            self.activates_itself = True
        else:
            self.add_event_input("in")
        self.add_event_output("out1", fires="state", state=0)
        self.add_event_output("out2", fires="state", state=1)
        self.add_event_output("all", fires="activation")

    def initial_discrete_state(self, p):
        return np.array([math.inf, p.initial if p.initial >= 0.0 else math.inf, 0.0])

    @staticmethod
    def update(t, x, z, u, p, fired):
        if z[2] == p.n - 1:
            z[1] = t + p.delay
        else:
            z[0] = t + p.delay
        z[2] = float((int(z[2]) + 1) % p.n)


class ExtractActivation(Block):
    """The activation of a signal as an event.

    Equation: ``out`` fires at every activation of the block, which inherits it from the
    blocks driving u (the instants its value may change).
    Inputs: u (inherited size, not read). Outputs: none.
    Events: event output ``out``.
    Xcos: Extract_Activation (a superblock: an inherited IFTHEL_f whose two outputs are
    joined by a CLKSOMV_f).
    """

    type_name = "extract_activation"
    category = "events"
    xcos = "Extract_Activation"

    def setup(self, p):
        self.add_input("u")
        self.add_event_output("out", fires="activation")


class EdgeTrigger(Block):
    """An event at each edge of a discrete signal.

    Equation: at each activation, with p the input at the activation before (0 at the
    first): a rising edge is p <= 0 < u or p < 0 <= u, a falling edge the same for -u;
    ``edge`` = 1 on an edge of the chosen kind, else 0, and ``out`` fires when it is 1;
    then p = u.
    Inputs: u (size 1). Outputs: edge (1 or 0).
    Parameters: edge (``rising``, ``falling`` or ``both``).
    Events: no event input (activated with the blocks driving u, which must be discrete);
    event output ``out``.
    Xcos: EDGE_TRIGGER (a superblock: EDGETRIGGER then an inherited IFTHEL_f; the same
    tests, from EDGETRIGGER's C code).
    """

    type_name = "edge_trigger"
    category = "events"
    xcos = "EDGE_TRIGGER"
    parameters = (Param("edge", "choice", "rising", "which edges fire",
                        choices=("rising", "falling", "both")),)

    def setup(self, p):
        self.add_input("u", size=1)
        self.add_output("edge", size=1)
        self.add_event_output("out", fires="activation", when="edge", value=1.0)
        self._edge = {"rising": 1, "falling": -1, "both": 0}[p.edge]

    def derived(self, p):
        return {"kind": self._edge}

    def initial_discrete_state(self, p):
        return np.zeros(1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        zp, v = z[0], u.u[0]
        if p.kind != 0:
            zp, v = zp * p.kind, v * p.kind
            hit = (zp <= 0.0 and v > 0.0) or (zp < 0.0 and v >= 0.0)
        else:
            hit = ((zp <= 0.0 and v > 0.0) or (zp < 0.0 and v >= 0.0)
                   or (zp > 0.0 and v <= 0.0) or (zp >= 0.0 and v < 0.0))
        y.edge[0] = 1.0 if hit else 0.0

    @staticmethod
    def update(t, x, z, u, p, fired):
        z[0] = u.u[0]


class AndLog(Block):
    """Logical and of two event inputs, as a signal.

    Equation: at each activation, y = 1 if both event inputs fired in this event, else -1;
    between activations y holds (0 before the first).
    Outputs: y (size 1). Events: event inputs ``in1``, ``in2``.
    Xcos: ANDLOG_f (the same values). Under ``semantics: xcos`` two clocks' ticks at one
    instant are separate events, as in Xcos, so only events of one origin (one clock through
    a split, an if-then-else's output) fire together.
    """

    type_name = "and_log"
    category = "events"
    xcos = "ANDLOG_f"
    outputs_take_fired = True

    def setup(self, p):
        self.add_output("y", size=1)
        self.add_event_input("in1")
        self.add_event_input("in2")
        self.event_inputs_optional = True

    @staticmethod
    def outputs(t, x, z, u, p, y, fired):
        y.y[0] = 1.0 if fired[0] and fired[1] else -1.0


class EventAnd(Block):
    """An event when two event inputs fire together.

    Equation: ``out`` fires, within the same event, at each event where both ``in1`` and
    ``in2`` fire; ``both`` is 1 then, -1 at an event of only one of them.
    Outputs: both (size 1). Events: event inputs ``in1``, ``in2``; event output ``out``.
    Xcos: ANDBLK (a superblock: ANDLOG_f, then an IFTHEL_f activated by the second input).
    """

    type_name = "event_and"
    category = "events"
    xcos = "ANDBLK"
    outputs_take_fired = True

    def setup(self, p):
        self.add_output("both", size=1)
        self.add_event_input("in1")
        self.add_event_input("in2")
        self.event_inputs_optional = True
        self.add_event_output("out", fires="activation", when="both", value=1.0)

    @staticmethod
    def outputs(t, x, z, u, p, y, fired):
        y.both[0] = 1.0 if fired[0] and fired[1] else -1.0
