"""The YAML texts ``blocksim import`` writes, built as data and written by one emitter.

An Xcos file is untrusted, and every text in it (a block's label, the file's name, the
context, a parameter's Scilab text) may hold line breaks: ``\\n``, ``\\r``, and the ones YAML
also honours, NEL (U+0085), LINE SEPARATOR (U+2028) and PARAGRAPH SEPARATOR (U+2029). Such
a text written raw into a comment or a plain scalar would add YAML lines of the file's choosing
(a ``plugins:`` section, say). So the importer builds each output file as plain data (dicts,
lists, strings, numbers) and this module writes it:

- a string is written plain only when it is a name, a dotted port reference or a link
  (``a.y -> b.u, c.u``) made of ``[A-Za-z0-9_. ,>-]``, and is not a word YAML reads as
  something else; every other string is double-quoted, with every character outside
  printable ASCII escaped (``\\u2028``, ``\\x85``, ``\\n``);
- a comment (the block's Xcos type and label, kept for the reader) is reduced to printable
  ASCII, anything else written as a ``\\uXXXX`` escape, so it cannot end its line;
- the text written is parsed back by blocksim's own YAML reader and must be exactly the data
  meant (:func:`dump` raises :class:`EmitError` otherwise): no key, value or line more.
"""
from __future__ import annotations

import math
import re

from blocksim.engine.diagram.yamlio import load_yaml
from blocksim.engine.errors import DiagramError


class EmitError(Exception):
    """The text written does not read back as the data (a bug of the emitter: nothing is
    written then)."""


class Flow(dict):
    """A mapping written on one line: ``{type: gain, gain: 2}``."""


class Block(list):
    """A list written one item a line (``- a.y -> b.u``), not in flow style."""


class Commented:
    """A value with a comment: ``above`` (a line before its key) and/or ``after`` (at the end
    of its key's line)."""

    __slots__ = ("value", "above", "after")

    def __init__(self, value, above: str = "", after: str = ""):
        self.value, self.above, self.after = value, above, after


_PLAIN_FLOW = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")
_PLAIN_BLOCK = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*( ?-> ?[A-Za-z_][A-Za-z0-9_.]*"
                          r"(, ?[A-Za-z_][A-Za-z0-9_.]*)*)?")
#: words blocksim's YAML reader (YAML 1.2 booleans and null) reads as something other than a
#: string (the read-back check would catch any other)
_RESERVED = {"true", "false", "null"}
_SAFE = re.compile(r"[ -~]*")


def comment_text(text) -> str:
    """``text`` as printable ASCII: every other character (line breaks among them) written as
    an escape, so a comment made of it cannot end its line."""
    out = []
    for ch in str(text):
        o = ord(ch)
        if 0x20 <= o <= 0x7E:
            out.append(ch)
        elif o <= 0xFF:
            out.append(f"\\x{o:02x}")
        elif o <= 0xFFFF:
            out.append(f"\\u{o:04x}")
        else:
            out.append(f"\\U{o:08x}")
    s = "".join(out)
    assert _SAFE.fullmatch(s)
    return s


def _quoted(s: str) -> str:
    out = ['"']
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif 0x20 <= o <= 0x7E:
            out.append(ch)
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif o <= 0xFF:
            out.append(f"\\x{o:02x}")
        elif 0xD800 <= o <= 0xDFFF:
            raise EmitError("a lone surrogate in a string")
        elif o <= 0xFFFF:
            out.append(f"\\u{o:04x}")
        else:
            out.append(f"\\U{o:08x}")
    out.append('"')
    return "".join(out)


def scalar(v, flow: bool = True) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return ".nan"
        if math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)
    if isinstance(v, str):
        pat = _PLAIN_FLOW if flow else _PLAIN_BLOCK
        if pat.fullmatch(v) and v.lower() not in _RESERVED:
            return v
        return _quoted(v)
    if v is None:
        return "null"
    raise EmitError(f"cannot write a {type(v).__name__}")


def _flow(v) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{scalar(k)}: {_flow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    if isinstance(v, Commented):
        raise EmitError("a comment inside a flow value")
    return scalar(v)


def _is_block(v) -> bool:
    if isinstance(v, Flow):
        return False
    if isinstance(v, dict):
        return bool(v)
    return isinstance(v, Block) and bool(v)


def _emit(v, indent: int, out: list):
    pad = " " * indent
    if isinstance(v, dict):
        for k, x in v.items():
            above = after = ""
            if isinstance(x, Commented):
                above, after, x = x.above, x.after, x.value
            if above:
                out.append(f"{pad}# {comment_text(above)}")
            tail = f"   # {comment_text(after)}" if after else ""
            key = scalar(k)
            if _is_block(x):
                out.append(f"{pad}{key}:{tail}")
                _emit(x, indent + 2, out)
            else:
                out.append(f"{pad}{key}: {_flow(x)}{tail}")
    else:
        for x in v:
            above = after = ""
            if isinstance(x, Commented):
                above, after, x = x.above, x.after, x.value
            if above:
                out.append(f"{pad}# {comment_text(above)}")
            tail = f"   # {comment_text(after)}" if after else ""
            if _is_block(x):
                raise EmitError("a block value inside a block list")
            text = scalar(x, flow=False) if isinstance(x, str) else _flow(x)
            out.append(f"{pad}- {text}{tail}")


def plain(v):
    """The data without its comments and style marks (what reading the text gives back)."""
    if isinstance(v, Commented):
        return plain(v.value)
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    return v


def same(a, b) -> bool:
    """Equal as YAML data, types included (True is not 1, 1 is not 1.0; NaN equals NaN)."""
    if isinstance(a, dict) or isinstance(b, dict):
        return isinstance(a, dict) and isinstance(b, dict) and list(a) == list(b) and all(
            same(a[k], b[k]) for k in a)
    if isinstance(a, list) or isinstance(b, list):
        return isinstance(a, list) and isinstance(b, list) and len(a) == len(b) and all(
            same(x, y) for x, y in zip(a, b))
    if type(a) is not type(b):
        return False
    if isinstance(a, float) and math.isnan(a):
        return math.isnan(b)
    return a == b


def dump(data: dict, header: list[str] = (), name: str = "<import>") -> str:
    """The YAML text of ``data`` (a top-level mapping), ``header`` as comment lines first.
    Raises :class:`EmitError` unless the text reads back as exactly ``plain(data)``."""
    out = [f"# {comment_text(h)}" for h in header]
    _emit(data, 0, out)
    for line in out:
        if not _SAFE.fullmatch(line):
            raise EmitError(f"a line holds a character outside printable ASCII: {line[:60]!r}")
    text = "\n".join(out) + "\n"
    try:
        back = load_yaml(text, name)
    except DiagramError as exc:
        raise EmitError(f"the YAML written does not read back ({exc})") from None
    if not same(plain(data), _unwrap(back)):
        raise EmitError("the YAML written does not read back as the data meant")
    return text


def _unwrap(v):
    if isinstance(v, dict):
        return {k: _unwrap(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_unwrap(x) for x in v]
    return v
