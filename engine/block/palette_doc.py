"""The palette as text and Markdown (``blocksim blocks``, docs/blocks.md)."""
from __future__ import annotations

import inspect

PALETTE_ORDER = ("sources", "math", "nonlinear", "continuous", "discrete", "delay", "sinks",
                 "domain", "friction")


def _size_text(size) -> str:
    if isinstance(size, int):
        return str(size)
    if size is None:
        return "inherited"
    if isinstance(size, str):
        return f"size of {size}"
    return "computed"


def _example_value(q):
    """A value inside ``q``'s bounds, to instantiate a block whose parameter is required."""
    if q.kind in ("float", "vector", "matrix", "int"):
        v = (q.min + 1) if q.min is not None else (min(q.max, 1) if q.max is not None else 1)
        return int(v) if q.kind == "int" else float(v)
    if q.kind == "expr":
        return "0"
    if q.kind == "choice":
        return q.choices[0] if q.choices else None
    if q.kind == "bool":
        return False
    return "x"


def block_ports(cls):
    """``(ports, exact)``: the ports of ``cls`` built with default parameters (``exact``), or
    with example values for required ones (not exact), or ``None`` when that fails."""
    from blocksim.engine.block.api import convert_param, make_params

    example = dict(getattr(cls, "doc_example", {}) or {})
    exact = all(not q.required for q in cls.parameters)
    try:
        values = {}
        for q in cls.parameters:
            raw = example[q.name] if q.name in example else (
                _example_value(q) if q.required else q.default)
            values[q.name] = convert_param(q, tuple(raw) if isinstance(raw, list) else raw)
        blk = cls("example", make_params(cls, values), {})
    except Exception:
        return None, exact
    rules = getattr(cls, "feedthrough_rules", {}) or {}
    ports = {
        "inputs": [(i.name, _size_text(i.size)) for i in blk.inputs],
        "outputs": [(o.name, _size_text(o.size) + _feedthrough_text(o, rules))
                    for o in blk.outputs_],
        "event inputs": list(blk.event_inputs),
        "event outputs": list(blk.event_outputs),
    }
    return ports, exact


def _feedthrough_text(o, rules) -> str:
    """How output port ``o`` depends on the inputs: the class's rule when it declares one
    (the feedthrough depends on the parameters), else what this instance declares."""
    if o.name in rules:
        return f", {rules[o.name]}"
    if o.depends_on is None:
        return ""
    if not o.depends_on:
        return ", not direct feedthrough"
    return f", depends directly on {', '.join(o.depends_on)}"


def _default_text(q) -> str:
    if q.required:
        return "required"
    d = q.default
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, float):
        return f"{d:g}"
    if isinstance(d, (list, tuple)):
        return "[" + ", ".join(str(x) for x in d) + "]"
    return str(d)


def _grouped(reg):
    groups: dict[str, list] = {}
    for name in reg.names():
        cls = reg.get(name)
        groups.setdefault(cls.category, []).append(cls)
    order = [c for c in PALETTE_ORDER if c in groups] + sorted(set(groups) - set(PALETTE_ORDER))
    return [(c, groups[c]) for c in order]


def _port_lines(cls) -> list[str]:
    ports, exact = block_ports(cls)
    if ports is None:
        return ["ports depend on parameters"]
    lines = []
    for kind in ("inputs", "outputs"):
        items = ports[kind]
        txt = ", ".join(f"{n} ({s})" for n, s in items) if items else "none"
        lines.append(f"{kind}: {txt}")
    for kind in ("event inputs", "event outputs"):
        if ports[kind]:
            lines.append(f"{kind}: {', '.join(ports[kind])}")
    if not exact:
        lines.append("(ports shown for example values of the required parameters; they may "
                     "depend on the parameters)")
    return lines


def _param_line(q) -> str:
    bits = [q.kind, f"default {_default_text(q)}" if not q.required else "required"]
    if q.bounds_text():
        bits.append(q.bounds_text())
    if q.kind == "choice" and q.choices:
        bits.append("one of " + ", ".join(map(str, q.choices)))
    if q.unit:
        bits.append(f"[{q.unit}]")
    return f"{q.name} ({'; '.join(bits)})" + (f": {q.doc}" if q.doc else "")


def _doc_body(cls) -> str:
    doc = inspect.cleandoc(cls.__doc__ or "")
    return doc.split("\n", 1)[1].strip() if "\n" in doc else ""


def palette_text(reg, one=None) -> str:
    out = []
    groups = [(one.category, [one])] if one is not None else _grouped(reg)
    for cat, classes in groups:
        if one is None:
            out.append(f"{cat}:")
        for cls in classes:
            xcos = f"  [Xcos: {cls.xcos}]" if cls.xcos else ""
            out.append(f"  {cls.type_name} - {cls.summary()}{xcos}")
            if one is not None and _doc_body(cls):
                out.append("")
                out.extend("    " + ln if ln else "" for ln in _doc_body(cls).splitlines())
                out.append("")
            out.extend(f"    {ln}" for ln in _port_lines(cls))
            if cls.parameters:
                out.append("    parameters:")
                out.extend(f"      {_param_line(q)}" for q in cls.parameters)
            else:
                out.append("    parameters: none")
        if one is None:
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def _md(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def palette_markdown(reg) -> str:
    out = ["# Block reference", "",
           "Generated by `blocksim blocks --markdown`; do not edit by hand.", ""]
    groups = _grouped(reg)
    for cat, classes in groups:
        out.append(f"- **{cat}**: " + ", ".join(f"[`{c.type_name}`](#{c.type_name})"
                                                for c in classes))
    out.append("")
    for cat, classes in groups:
        out += [f"## {cat.capitalize()}", ""]
        for cls in classes:
            out += [f'<a id="{cls.type_name}"></a>', "", f"### `{cls.type_name}`: "
                    f"{cls.summary()}", ""]
            if cls.xcos:
                out += [f"Mirrors Xcos `{cls.xcos}`.", ""]
            if cls.interpreted_only:
                out += [f"Runs interpreted only: it {cls.interpreted_only} (a diagram with "
                        "it runs interpreted on the `auto` engine; `--engine compiled` "
                        "refuses it).", ""]
            body = _doc_body(cls)
            if body:
                out += ["```text", body, "```", ""]
            ports, exact = block_ports(cls)
            if ports is None:
                out += ["Ports depend on the parameters.", ""]
            else:
                rows = [("input", n, s) for n, s in ports["inputs"]] + \
                       [("output", n, s) for n, s in ports["outputs"]] + \
                       [("event input", n, "") for n in ports["event inputs"]] + \
                       [("event output", n, "") for n in ports["event outputs"]]
                if rows:
                    out += ["| port | name | size |", "|---|---|---|"]
                    out += [f"| {k} | `{n}` | {_md(s)} |" for k, n, s in rows]
                else:
                    out.append("No ports.")
                if not exact:
                    out += ["", "*Ports shown for example values of the required "
                                "parameters.*"]
                out.append("")
            if cls.parameters:
                out += ["| parameter | kind | default | bounds | unit | description |",
                        "|---|---|---|---|---|---|"]
                for q in cls.parameters:
                    bounds = q.bounds_text() or (
                        "one of " + ", ".join(map(str, q.choices)) if q.choices else "")
                    out.append(f"| `{q.name}` | {q.kind} | {_md(_default_text(q))} | "
                               f"{_md(bounds)} | {_md(q.unit)} | {_md(q.doc)} |")
            else:
                out.append("No parameters.")
            out.append("")
    return "\n".join(out).rstrip() + "\n"


