"""Xcos blocks of the shipped demos and examples mapped to blocksim's routing, sequences,
discontinuities and linear blocks, and the older versions of blocks mapping.py maps
(MUX_f as MUX, CLSS_f as CLSS, ...). docs/xcos.md's table is generated from the rules
registered here into :data:`mapping.MAPPERS`."""
from __future__ import annotations

from blocksim.engine.xcos.mapping import MAPPERS, Mapped, Unmapped, rule
from blocksim.engine.xcos.mapping_events import _firing, _inner_params


def _as(gui: str):
    """The mapper of ``gui`` (an older block with the same dialog)."""
    return lambda b, P: MAPPERS[gui].fn(b, P)


for _old, _new in (("MUX_f", "MUX"), ("DEMUX_f", "DEMUX"),
                   ("CLR_f", "CLR"), ("DLR_f", "DLR"), ("INVBLK_f", "INVBLK"),
                   ("INTEGRAL", "INTEGRAL_m")):
    rule(_old, blocksim=MAPPERS[_new].blocksim,
         how=f"as {_new}: {MAPPERS[_new].how}" if MAPPERS[_new].how else f"as {_new}")(
        _as(_new))


@rule("SAMPLEHOLD_f", blocksim="samphold", how="")
def _samplehold_f(b, P):
    return Mapped("samphold", {}, ["u"], ["y"], ["in"])


@rule("SAT_f", blocksim="expression",
      how="y = min(max(slope * u1, Min), Max), zero crossing at both limits (Min, Max, Slope)")
def _sat_f(b, P):
    r = b.real("realParameters")          # (Xcos's model: [Min / Slope, Max / Slope, Slope])
    fb = [r[0] * r[2], r[1] * r[2], r[2]] if r.size == 3 else [-1.0, 1.0, 1.0]
    lo, hi, k = (P.value(i, [fb[i]]) for i in range(3))
    return Mapped("expression", {"inputs": 1, "expr": f"min(max(({k}) * u1, {lo}), {hi})",
                                 "zero_crossing": True}, ["u1"], ["y"])


@rule("CLINDUMMY_f", blocksim="dummy_state", how="x' = sin(t), no ports")
def _clindummy(b, P):
    return Mapped("dummy_state", {}, [], [])


def _datatype_double(P, i):
    if P.flag(i, 1) != 1:
        raise Unmapped("only datatype 1 (double) is mapped")


@rule("SELECT_m", blocksim="select_by_event",
      how="n (number of inputs), datatype 1; the output before the first event is 0")
def _select_m(b, P):
    _datatype_double(P, 0)
    n = P.flag(1, 2)
    return Mapped("select_by_event", {"n": n}, [f"u{k + 1}" for k in range(n)], ["y"],
                  [f"in{k + 1}" for k in range(n)])


@rule("SELECT_f", blocksim="select_by_event",
      how="n (number of inputs); the output before the first event is 0")
def _select_f(b, P):
    n = P.flag(0, 2)
    return Mapped("select_by_event", {"n": n}, [f"u{k + 1}" for k in range(n)], ["y"],
                  [f"in{k + 1}" for k in range(n)])


@rule("RELAY_f", blocksim="relay", how="n, initial (the initial connected input)")
def _relay_f(b, P):
    n = P.flag(0, 2)
    return Mapped("relay", {"n": n, "initial": P.flag(1, 1)}, [f"u{k + 1}" for k in range(n)],
                  ["y"], [f"in{k + 1}" for k in range(n)])


_RULES = {0: "int", 1: "round", 2: "ceil", 3: "floor"}


@rule("M_SWITCH", blocksim="multiport_switch",
      how="n (data inputs), base (zero-based: 0), rule (0 int, 1 round, 2 ceil, 3 floor)")
def _m_switch(b, P):
    n = P.flag(0, 2)
    rule_ = P.flag(2, 3)
    if rule_ not in _RULES:
        raise Unmapped(f"rounding rule {rule_} is not one of 0..3")
    return Mapped("multiport_switch", {"n": n, "base": 0 if P.flag(1, 1) == 0 else 1,
                                       "rule": _RULES[rule_]},
                  ["c"] + [f"u{k + 1}" for k in range(n)], ["y"])


@rule("Counter", blocksim="counter", how="minimum, maximum, rule (1 increment, 2 decrement)")
def _counter(b, P):
    direction = {1: "increment", 2: "decrement"}.get(P.flag(2, 1))
    if direction is None:
        raise Unmapped("the rule must be 1 or 2")
    return Mapped("counter", {"minimum": P.flag(0, 1), "maximum": P.flag(1, 2),
                              "direction": direction}, [], ["y"], ["in"])


@rule("Modulo_Count", blocksim="modulo_counter", how="initial, base (the upper limit)")
def _modulo(b, P):
    return Mapped("modulo_counter", {"initial": P.flag(0, 0), "base": P.flag(1, 2)}, [],
                  ["y"], ["in"])


@rule("SAWTOOTH_f", blocksim="sawtooth", how="")
def _sawtooth(b, P):
    return Mapped("sawtooth", {}, [], ["y"], ["in"])


@rule("REGISTER", "REGISTER_f", blocksim="shift_register", how="initial (the register)")
def _register(b, P):
    return Mapped("shift_register", {"initial": P.value(0, b.real("dState"))}, ["u"], ["y"],
                  ["in"])


@rule("DELAY_f", blocksim="discrete_delay",
      how="period, first tick (its inner EVTDLY_f's dialog), initial (its inner REGISTER_f's)")
def _delay_f(b, P):
    e, Q = _inner_params(b, "EVTDLY_f", P)
    g, R = _inner_params(b, "REGISTER_f", P)
    m = Mapped("discrete_delay", {"period": Q.value(0, e.real("realParameters")[0:1]),
                                  "initial": R.value(0, g.real("dState")),
                                  "first": Q.number(1, [_firing(e, 0, 0.0)])}, ["u"], ["y"])
    P.notes.extend(Q.notes + R.notes)
    return m


_QUANT = {1: "round", 2: "trunc", 3: "floor", 4: "ceil"}


@rule("QUANT_f", blocksim="quantizer", how="step, method (1 round, 2 trunc, 3 floor, 4 ceil)")
def _quant(b, P):
    meth = _QUANT.get(P.flag(1, 1))
    if meth is None:
        raise Unmapped("the quantization type must be 1..4")
    return Mapped("quantizer", {"step": P.value(0, b.real("realParameters")), "method": meth},
                  ["u"], ["y"])


@rule("HYSTHERESIS", blocksim="hysteresis",
      how="on, off, on_value, off_value (switching always located as a zero crossing)")
def _hyst(b, P):
    r = b.real("realParameters")
    return Mapped("hysteresis", {k: P.value(i, r[i:i + 1]) for i, k in
                                 enumerate(("on", "off", "on_value", "off_value"))},
                  ["u"], ["y"])


def _clss_from_model(b):
    """A, B, C, D, x0 from the model Xcos computed (rpar = [A(:); B(:); C(:); D(:)], the
    state), for a dialog the translator cannot read ("eye(A)"): the input and output sizes
    are the ports' (where they make rpar's length), else the ones that do (unique, or 1 and
    1)."""
    x0 = b.real("state")
    n = x0.size
    r = b.real("realParameters")
    rest = r.size - n * n
    sols = [(m, q) for m in range(1, 33) for q in range(1, 33) if n * m + q * n + q * m == rest]
    if n == 0 or not sols:
        raise Unmapped("its model does not hold a state space's matrices")
    ins, outs = b.port_list("in"), b.port_list("out")
    ports = (ins[0].size if ins else None, outs[0].size if outs else None)
    if ports in sols:                     # the ports' sizes, where Xcos wrote them
        m, q = ports
    else:
        m, q = (1, 1) if (1, 1) in sols else (sols[0] if len(sols) == 1 else (None, None))
    if m is None:
        raise Unmapped("its model's input and output sizes are ambiguous")
    A = r[:n * n].reshape((n, n), order="F")
    B = r[n * n:n * n + n * m].reshape((n, m), order="F")
    C = r[n * n + n * m:n * n + n * m + q * n].reshape((q, n), order="F")
    D = r[n * n + n * m + q * n:].reshape((q, m), order="F")
    return {"A": A.tolist(), "B": B.tolist(), "C": C.tolist(),
            "D": D.tolist() if D.any() else 0, "x0": x0.tolist()}


_clss = MAPPERS["CLSS"]


def _d_shaped(params):
    """D written as a flat list (``[0;0]`` read as [0, 0]) shaped as rows of C x columns of
    B, column by column as Scilab stores it."""
    import numpy as np
    D = params.get("D")
    if not isinstance(D, list) or not D or isinstance(D[0], list):
        return params
    C = np.atleast_2d(np.asarray(params["C"], dtype=float))
    B = np.asarray(params["B"], dtype=float)
    n = np.asarray(params["A"], dtype=float).reshape(C.shape[1], -1).shape[0]
    m = 1 if B.ndim < 2 else (B.shape[1] if B.shape[0] == n else 1)
    if len(D) == C.shape[0] * m:
        params = dict(params, D=np.asarray(D, dtype=float).reshape((C.shape[0], m),
                                                                    order="F").tolist())
    return params


def _clss_or_model(b, P):
    if not b.port_list("in"):             # B = []: no input
        A, C, x0 = (P.value(i) for i in (0, 2, 4))
        return Mapped("state_space_free", {"A": A if isinstance(A, list) else [[A]],
                                           "C": C if isinstance(C, list) else [[C]],
                                           "x0": x0}, [], ["y"])
    try:
        m = _clss.fn(b, P)
        m.params = _d_shaped(m.params)
        return m
    except Unmapped as exc:
        if "parameter" not in str(exc):
            raise
        P.notes.append(f"A, B, C, D, x0 not translated ({exc}): the matrices Xcos computed "
                       "are used")
        return Mapped("state_space", _clss_from_model(b), ["u"], ["y"])


rule("CLSS", "CLSS_f", blocksim="state_space",
     how=_clss.how + " (a dialog not translated: the matrices Xcos computed)")(_clss_or_model)


def _tclss(b, P):
    m = _clss_or_model(b, P)
    return Mapped("state_space_jump", m.params, ["u", "x_new"], ["y"], ["jump"], notes=m.notes)


rule("TCLSS", "TCLSS_f", blocksim="state_space_jump",
     how="A, B, C, D, x0; input 2 and the event input: the state's jump")(_tclss)


_dollar = MAPPERS["DOLLAR_m"]


def _dollar_any(b, P):
    if b.port_list("evin"):
        return _dollar.fn(b, P)
    return Mapped("unit_delay_inherited", {"initial": P.value(0, b.real("dState"))}, ["u"],
                  ["y"])


rule("DOLLAR_m", "DOLLAR", "DOLLAR_f", blocksim="unit_delay, unit_delay_inherited",
     how="initial; without an event input (the inheriting form): unit_delay_inherited")(
    _dollar_any)


@rule("SWITCH_f", blocksim="expression", how="y = the connected input (its dialog's choice)")
def _switch_f(b, P):
    n = len(b.port_list("in"))
    k = P.flag(1, 1)
    if not 1 <= k <= n:
        raise Unmapped(f"connected input {k} is not one of 1..{n}")
    return Mapped("expression", {"inputs": n, "expr": f"u{k}"},
                  [f"u{j + 1}" for j in range(n)], ["y"])


@rule("SELF_SWITCH", blocksim="expression",
      how="y = u (closed) or 0 (open): its inner SWITCH_f's connected input")
def _self_switch(b, P):
    from blocksim.engine.xcos.mapping_events import _inner_params
    s, Q = _inner_params(b, "SWITCH_f", P)
    closed = Q.flag(1, 1) == 1
    return Mapped("expression", {"inputs": 1, "expr": "u1" if closed else "0"}, ["u1"], ["y"])
