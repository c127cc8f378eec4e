"""The paper's domain blocks written for Xcos: each a small group of Xcos 6.1 palette blocks.

blocksim's domain blocks (the motor, the tissue, the RFPT deformer, the tracking policies,
...) have no block of their own in Xcos. The export writes each as the Xcos blocks that
compute the same equations (the blocks' ``outputs``/``derivatives`` in ``blocks/*.py``):

- a stateless block: one EXPRESSION per output the diagram uses (zero crossings off: the
  equations are smooth or, for the tissue's ``abs``, continuous), its parameters inlined as
  numbers in the grouping blocksim computes them in (``2*Lambda`` is one number, as in the
  block's code);
- a stateful block: EXPRESSIONs for its derivatives feeding INTEGRAL_m chains (``inertia``:
  T/I -> q̇ -> q; ``dc_motor``: q̈ -> q̇ -> q and Q̇_e -> Q_e);
- ``signal`` (an expression of t): an EXPRESSION of u1 fed by the diagram's one TIME_f;
- ``rfpt_deformer`` with the saturation σ: EXPRESSION (A_c (response - desired)) ->
  SATURATION(1, -1) -> EXPRESSION ((previous + K_c)(1 + B_c σ) - K_c).

A blocksim input may feed several Xcos inputs of its group (the writer fans it out with a
SPLIT_f), and an output may come from any block inside the group. Vector signals are refused
(EXPRESSION is scalar), naming the block.
"""
from __future__ import annotations

import math

from blocksim.engine.xcos.scitext import ExportError, _num, scilab_expr


def c(v) -> str:
    """A number as a Scilab factor (negative ones parenthesized)."""
    v = float(v)
    if not math.isfinite(v):
        raise ExportError(f"parameter value {v} cannot be written in an expression")
    s = _num(v)
    return f"({s})" if v < 0 else s


class Group:
    """What a group builder writes with: blocks, links, and the blocksim ports they serve."""

    def __init__(self, writer, cb, used_outputs, data, shared):
        self.w, self.cb, self.data, self.shared = writer, cb, data, shared
        self.p = cb.params
        self.used = used_outputs                       # output names the diagram reads
        self.inputs = {n: [] for n in _names(cb.block.inputs)}
        self.outputs = {o.name: None for o in cb.block.outputs_}
        for n, size in cb.block.sizes.items():
            if size != 1:
                raise ExportError(f"port '{n}' has size {size}; its Xcos group (EXPRESSION "
                                  "blocks) takes scalar signals only")

    def block(self, gui, exprs, what, n_in, n_out=1):
        return self.w.block(gui, exprs, f"{self.cb.name}/{what}", n_in, n_out, 0, 0, size=1)

    def expr(self, what, text, *feeds):
        """An EXPRESSION of u1..un, input k fed by feeds[k] (a blocksim input name, or an
        Xcos output port id from inside the group); its output port."""
        b = self.block("EXPRESSION", [str(len(feeds)), text, "0"], what, len(feeds))
        for k, f in enumerate(feeds):
            self.feed(f, b["in"][k])
        return b["out"][0]

    def integral(self, what, x0, feed):
        b = self.block("INTEGRAL_m", [_num(x0), "0", "0", "1", "-1"], what, 1)
        self.feed(feed, b["in"][0])
        return b["out"][0]

    def feed(self, src, dst):
        if src in self.inputs:
            self.inputs[src].append(dst)
        else:
            self.data.setdefault(src, []).append(dst)

    def time(self):
        if "time" not in self.shared:
            self.shared["time"] = self.w.block("TIME_f", [], "t", 0, 1, 0, 0,
                                              size=1)["out"][0]
        return self.shared["time"]

    def ports(self):
        for n in self.used:
            if self.outputs.get(n) is None:
                raise ExportError(f"output '{n}' has no Xcos form in its group")
        return {"in": [self.inputs[n] for n in _names(self.cb.block.inputs)],
                "out": [self.outputs[o.name] for o in self.cb.block.outputs_],
                "evin": [], "evout": []}


def _signal(g, model):
    ctx = dict(getattr(g.cb.block, "context", None) or model.context)
    text = scilab_expr(g.p.expr, ctx, {"t": "u1"})
    g.outputs["y"] = g.expr("y", text, g.time())


def _pd_tracking(g, model):
    L = g.p.Lambda          # qdd_ref + 2L (qd_ref - qd) + L^2 (q_ref - q)
    if "qdd_des" in g.used:
        g.outputs["qdd_des"] = g.expr("qdd_des", f"u3+{c(2 * L)}*(u2-u5)+{c(L * L)}*(u1-u4)",
                                      "q_ref", "qd_ref", "qdd_ref", "q", "qd")


def _pid_tracking(g, model):
    L = g.p.Lambda          # qdd_ref + L^3 e_I + 3 L^2 (q_ref - q) + 3 L (qd_ref - qd)
    if "qdd_des" in g.used:
        g.outputs["qdd_des"] = g.expr(
            "qdd_des", f"u3+{c(L ** 3)}*u6+{c(3 * L * L)}*(u1-u4)+{c(3 * L)}*(u2-u5)",
            "q_ref", "qd_ref", "qdd_ref", "q", "qd", "e_int")


def _linear_drag(g, model):
    p = g.p
    k = p.nu * p.S          # F = -C (nu S qd), Q = nu S F
    f = f"{c(-p.C)}*({c(k)}*u1)"
    if "F" in g.used:
        g.outputs["F"] = g.expr("F", f, "qd")
    if "Q" in g.used:
        g.outputs["Q"] = g.expr("Q", f"{c(k)}*({f})", "qd")


def _tissue_friction(g, model):
    p = g.p                 # w = nu qd, r = w/Dw: F = -(Cw r/(1+|r|) - Aw r^3/(1+(w/Bw)^4))
    w = f"({c(p.nu)}*u1)"
    r = f"({w}/{c(p.Dw)})"
    f = f"-({c(p.Cw)}*({r}/(1+abs({r})))-{c(p.Aw)}*{r}^3/(1+({w}/{c(p.Bw)})^4))"
    if "F" in g.used:
        g.outputs["F"] = g.expr("F", f, "qd")
    if "Q" in g.used:
        g.outputs["Q"] = g.expr("Q", f"{c(p.nu * p.S)}*({f})", "qd")


def _dc_motor_inverse(g, model):
    p = g.p                 # Qe_des = Theta qdd + b qd + m g S sin(nu q) + C nu^2 S^2 qd
    cq = -p.C * p.nu * p.nu * p.S * p.S
    qe = (f"({c(p.Theta)}*u1+{c(p.b)}*u3+{c(p.m * p.g * p.S)}*sin({c(p.nu)}*u2)"
          f"-{c(cq)}*u3)")
    if "Qe_des" in g.used:
        g.outputs["Qe_des"] = g.expr("Qe_des", qe, "qdd_req", "q", "qd")
    if "U" in g.used:       # U = (R/K) Qe_des + K qd
        g.outputs["U"] = g.expr("U", f"{c(p.R / p.K)}*{qe}+{c(p.K)}*u3", "qdd_req", "q", "qd")


def _rfpt_deformer(g, model):
    p = g.p
    if "y" not in g.used:
        return
    if p.enabled == 0.0:    # the non-adaptive design: 'desired' through
        g.outputs["y"] = g.expr("y", "u1", "desired")
        return
    arg = g.expr("arg", f"{c(p.Ac)}*(u1-u2)", "response", "desired")
    if p.sigma == "sat":    # eq. (8)
        b = g.block("SATURATION", ["1", "-1", "0"], "sigma", 1)
        g.feed(arg, b["in"][0])
        s, sig = "u2", b["out"][0]
    else:
        s, sig = ("(u2/(1+abs(u2)))" if p.sigma == "sigma2" else "tanh(u2)"), arg
    g.outputs["y"] = g.expr("y", f"(u1+{c(p.Kc)})*(1+{c(p.Bc)}*{s})-{c(p.Kc)}",
                            "previous", sig)


def _inertia(g, model):
    p = g.p                 # q'' = T / I, integrated twice
    qdd = g.expr("qdd", f"u1/{c(p.I)}", "T")
    qd = g.integral("qd", p.qd0, qdd)
    g.outputs.update(qdd=qdd, qd=qd, q=g.integral("q", p.q0, qd))


def _dc_motor(g, model):
    p = g.p                 # eq. (3): q'' = (Qe + Q_ext - b qd - m g S sin(nu q)) / Theta,
    #                         Qe' = (-R Qe - K^2 qd + K U) / L
    # the loops close through the integrators: create them first, feed them after
    i_qd = g.block("INTEGRAL_m", [_num(p.qd0), "0", "0", "1", "-1"], "qd", 1)
    i_q = g.block("INTEGRAL_m", [_num(p.q0), "0", "0", "1", "-1"], "q", 1)
    i_qe = g.block("INTEGRAL_m", [_num(p.Qe0), "0", "0", "1", "-1"], "Qe", 1)
    qd, q, qe = i_qd["out"][0], i_q["out"][0], i_qe["out"][0]
    qdd = g.expr("qdd", f"(u1+u2-{c(p.b)}*u3-{c(p.m * p.g * p.S)}*sin({c(p.nu)}*u4))/"
                        f"{c(p.Theta)}", qe, "Q_ext", qd, q)
    dqe = g.expr("dQe", f"({c(-p.R)}*u1-{c(p.K * p.K)}*u2+{c(p.K)}*u3)/{c(p.L)}", qe, qd, "U")
    g.feed(qdd, i_qd["in"][0])
    g.feed(qd, i_q["in"][0])
    g.feed(dqe, i_qe["in"][0])
    g.outputs.update(q=q, qd=qd, qdd=qdd, Qe=qe)


#: blocksim type -> its group builder
GROUPS = {"signal": _signal, "pd_tracking": _pd_tracking, "pid_tracking": _pid_tracking,
          "linear_drag": _linear_drag, "tissue_friction": _tissue_friction,
          "dc_motor_inverse": _dc_motor_inverse, "rfpt_deformer": _rfpt_deformer,
          "inertia": _inertia, "dc_motor": _dc_motor}

def _names(ports):
    return [getattr(p, "name", p) for p in ports]
