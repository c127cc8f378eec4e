"""Xcos's Events palette mapped to blocksim's ``blocks/events.py`` (docs/xcos.md's table is
generated from the rules registered here into :data:`mapping.MAPPERS`)."""
from __future__ import annotations

from blocksim.engine.xcos.mapping import Mapped, Params, Unmapped, rule
from blocksim.engine.xcos.xcosfile import XBlock


def inner(b: XBlock, gui: str) -> XBlock:
    """The one block of type ``gui`` inside the superblock ``b`` (Xcos's composite blocks
    keep their parameters there)."""
    found = [x for x in (b.child.blocks if b.child else []) if x.gui == gui]
    if len(found) != 1:
        raise Unmapped(f"a {b.gui} without its inner {gui}")
    return found[0]


def _firing(b: XBlock, k: int = 0, default: float = -1.0) -> float:
    """The initial firing time of event output ``k + 1`` (Xcos's model.firing), -1: none."""
    outs = b.port_list("evout")
    if k < len(outs) and outs[k].initial is not None:
        return float(outs[k].initial)
    return default


def _inner_params(b: XBlock, gui: str, P: Params) -> tuple[XBlock, Params]:
    """The inner block and its dialog's reader, with the names the outer one may use."""
    x = inner(b, gui)
    Q = Params(x, P.rename)
    Q.known = P.known
    return x, Q


@rule("CLOCK_f", blocksim="event_delay",
      how="repeat: true, delay and initial from its inner EVTDLY_f (ticks t + delay added up, "
          "as Xcos's)")
def _clock_f(b, P):
    e, Q = _inner_params(b, "EVTDLY_f", P)
    r = e.real("realParameters")
    m = Mapped("event_delay", {"delay": Q.value(0, r[0:1]),
                               "initial": Q.value(1, [_firing(e, 0, 0.0)]), "repeat": True},
               [], [], [], ["out"])
    P.notes.extend(Q.notes)
    return m


@rule("EVTDLY_f", blocksim="event_delay", how="delay, initial (an event t + delay after each "
      "activation)")
def _evtdly_f(b, P):
    r = b.real("realParameters")
    return Mapped("event_delay", {"delay": P.value(0, r[0:1]),
                                  "initial": P.value(1, [_firing(b)])}, [], [], ["in"], ["out"])


@rule("IFTHEL_f", blocksim="if_then_else",
      how="inherit (Xcos's Inherit 0); outputs then, else")
def _ifthel(b, P):
    inherit = P.flag(0, 1) != 1
    if inherit and b.port_list("evin"):
        inherit = False
    return Mapped("if_then_else", {"inherit": inherit}, ["u"], ["branch"],
                  [] if inherit else ["in"], ["then", "else"])


@rule("ESELECT_f", blocksim="event_select", how="n (number of outputs), inherit")
def _eselect(b, P):
    n = P.flag(0, len(b.port_list("evout")) or 2)
    inherit = P.flag(1, 1) == 0 and not b.port_list("evin")
    if n != len(b.port_list("evout")):
        raise Unmapped(f"{n} event outputs in its dialog, {len(b.port_list('evout'))} ports")
    return Mapped("event_select", {"n": n, "inherit": inherit}, ["u"], ["branch"],
                  [] if inherit else ["in"], [f"out{k + 1}" for k in range(n)])


@rule("CLKSOMV_f", "CLKSOM_f", blocksim="event_union", how="n = 3 event inputs")
def _clksom(b, P):
    n = len(b.port_list("evin")) or 3
    return Mapped("event_union", {"n": n}, [], [], [f"in{k + 1}" for k in range(n)], ["out"])


@rule("freq_div", blocksim="freq_div",
      how="ratio, phase (its inner Modulo_Count's; Xcos clamps the phase into 0..ratio-1)")
def _freq_div(b, P):
    mc, Q = _inner_params(b, "Modulo_Count", P)
    ph = Q.number(0, mc.real("dState")[0:1] if mc.real("dState").size else [0])
    df = Q.number(1, mc.ints("integerParameters")[0:1] if mc.ints("integerParameters").size
                  else [3])
    if not (float(ph).is_integer() and float(df).is_integer()):
        raise Unmapped(f"phase {ph!r} and division factor {df!r} must be integers")
    df = max(int(df), 1)                   # as Xcos's dialog does
    ph = min(abs(int(ph)), df - 1)
    P.notes.extend(Q.notes)
    return Mapped("freq_div", {"ratio": df, "phase": ph}, [], [], ["in"], ["out"])


def _zcross_direction(b: XBlock) -> str:
    """ZCROSS_f's family: its event delays per crossing direction (rpar [_, _, rising,
    falling] for one surface; -1: no event, 0: an event at the crossing) as a direction."""
    r = b.real("realParameters")
    if r.size != 4:
        raise Unmapped(f"its event table {list(r)} is not one surface's")
    rise, fall = float(r[2]), float(r[3])
    if rise > 0 or fall > 0:
        raise Unmapped(f"an event delayed after the crossing ({list(r)}) is not mapped")
    if rise == 0 and fall == 0:
        return "both"
    if rise == 0 or fall == 0:
        return "rising" if rise == 0 else "falling"
    raise Unmapped("its event table fires at no crossing")


@rule("NEGTOPOS_f", "POSTONEG_f", "ZCROSS_f", blocksim="zero_cross_event",
      how="direction: rising (NEGTOPOS_f), falling (POSTONEG_f), both (ZCROSS_f)")
def _zcross(b, P):
    default = {"NEGTOPOS_f": "rising", "POSTONEG_f": "falling", "ZCROSS_f": "both"}[b.gui]
    d = _zcross_direction(b) if b.real("realParameters").size else default
    return Mapped("zero_cross_event", {"direction": d}, ["u"], [], [], ["out"])


@rule("EVTVARDLY", blocksim="event_variable_delay", how="initial (its initial firing time)")
def _evtvardly(b, P):
    return Mapped("event_variable_delay", {"initial": P.value(0, [_firing(b)])}, ["u"], [],
                  ["in"], ["out"])


@rule("ENDBLK", blocksim="end", how="time: its inner END_c's final simulation time")
def _endblk(b, P):
    e, Q = _inner_params(b, "END_c", P)
    m = Mapped("end", {"time": Q.value(0, [_firing(e, 0, 1e8)])}, [], [], [], [])
    P.notes.extend(Q.notes)
    return m


@rule("MFCLCK_f", blocksim="event_cycle", how="delay (basic period), n; outputs out1, out2")
def _mfclck(b, P):
    r = b.real("realParameters")
    n = P.number(1, b.ints("integerParameters")[0:1] if b.ints("integerParameters").size
                 else [2])
    return Mapped("event_cycle", {"delay": P.value(0, r[0:1]), "n": int(n),
                                  "initial": _firing(b, 1, 0.0)},
                  [], [], ["in"], ["out1", "out2"])


@rule("MCLOCK_f", blocksim="event_cycle",
      how="repeat: true, delay, n (its inner MFCLCK_f's); outputs out2 (every n-th tick), all")
def _mclock(b, P):
    m, Q = _inner_params(b, "MFCLCK_f", P)
    r = m.real("realParameters")
    n = Q.number(1, m.ints("integerParameters")[0:1] if m.ints("integerParameters").size
                 else [2])
    out = Mapped("event_cycle", {"delay": Q.value(0, r[0:1]), "n": int(n),
                                 "initial": _firing(m, 1, 0.0), "repeat": True},
                 [], [], [], ["out2", "all"])
    P.notes.extend(Q.notes)
    return out


@rule("Extract_Activation", blocksim="extract_activation", how="")
def _extract_activation(b, P):
    return Mapped("extract_activation", {}, ["u"], [], [], ["out"])


@rule("EDGE_TRIGGER", blocksim="edge_trigger",
      how="edge: rising (1), falling (-1), both (0), from its inner EDGETRIGGER")
def _edge_trigger(b, P):
    e, Q = _inner_params(b, "EDGETRIGGER", P)
    ip = e.ints("integerParameters")
    v = Q.number(0, ip[0:1] if ip.size else [1])
    P.notes.extend(Q.notes)
    return Mapped("edge_trigger", {"edge": _EDGE[(v > 0) - (v < 0)]}, ["u"], [], [], ["out"])


_EDGE = {1: "rising", -1: "falling", 0: "both"}



@rule("ANDLOG_f", blocksim="and_log", how="1 when both event inputs fire together, else -1")
def _andlog(b, P):
    return Mapped("and_log", {}, [], ["y"], ["in1", "in2"])


@rule("ANDBLK", blocksim="event_and", how="an event when both event inputs fire together")
def _andblk(b, P):
    return Mapped("event_and", {}, [], [], ["in1", "in2"], ["out"])
