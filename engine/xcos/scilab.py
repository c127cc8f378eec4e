"""Scilab expressions and context scripts, translated to blocksim's expression language.

Xcos stores every block parameter as the Scilab text the user typed (``2*%pi*f``, ``[1;-1]``,
``[0 1; -2 -3]``) and the diagram context as a Scilab script (``a=2; w=3 // rad/s``). blocksim
never evaluates Scilab: this module parses the small part of the language that parameters
use (numbers, names, ``%pi %e %inf %t %f``, ``+ - * / ^ .* ./ .^``, comparisons ``< <= > >=
== ~= <>``, ``& | ~``, calls of the math functions, ``[ ]`` rows and columns) with a parser of
its own, limited in size and depth like :mod:`engine.diagram.expr`, and writes the same
meaning in blocksim's syntax. Anything else (strings, ``:``, transposes, ``if``, calls of other
functions) is an :class:`ScilabSyntaxError`, which the importer reports or replaces by the
value Xcos itself computed (the block's model parameters), saying so.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from blocksim.engine.diagram.expr import MAX_DEPTH, MAX_LENGTH

MAX_CONTEXT_LINES = 10_000


class ScilabSyntaxError(ValueError):
    pass


_TOKEN = re.compile(r"""
    (?P<num>(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?)
  | (?P<name>%?[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>\.\*|\./|\.\^|<=|>=|==|~=|<>|\*\*|[-+*/^<>&|~()\[\];,=])
  | (?P<ws>[ \t]+)
""", re.VERBOSE)

#: Scilab function -> blocksim function (same meaning)
FUNCTIONS = {"sin": "sin", "cos": "cos", "tan": "tan", "asin": "asin", "acos": "acos",
             "atan": "atan", "sinh": "sinh", "cosh": "cosh", "tanh": "tanh", "exp": "exp",
             "log": "log", "log10": "log10", "sqrt": "sqrt", "abs": "abs", "sign": "sign",
             "min": "min", "max": "max", "floor": "floor", "ceil": "ceil", "round": "round"}
CONSTANTS = {"%pi": "pi", "%e": "e", "%inf": "inf", "%t": "1", "%f": "0", "%T": "1",
             "%F": "0"}


@dataclass(frozen=True)
class Node:
    kind: str            # num, name, call, bin, un, matrix
    value: object = None
    args: tuple = ()


def tokenize(text: str) -> list[tuple[str, str]]:
    if len(text) > MAX_LENGTH:
        raise ScilabSyntaxError(f"longer than {MAX_LENGTH} characters")
    out, i = [], 0
    while i < len(text):
        m = _TOKEN.match(text, i)
        if not m:
            raise ScilabSyntaxError(f"cannot read {text[i:i + 10]!r}")
        i = m.end()
        kind = m.lastgroup
        if kind == "ws":
            out.append(("ws", " "))
            continue
        out.append((kind, m.group()))
    return out


class _Parser:
    """Precedence (low to high): | ; & ; comparisons ; + - ; * / ; unary - ~ ; ^."""

    def __init__(self, text: str):
        self.text = text
        self.toks = tokenize(text)
        self.i = 0
        self.depth = 0
        self.in_matrix = 0

    # whitespace matters only inside [ ] (it separates elements)
    def peek(self, skip_ws=True):
        j = self.i
        while skip_ws and j < len(self.toks) and self.toks[j][0] == "ws":
            j += 1
        return self.toks[j] if j < len(self.toks) else ("end", "")

    def next(self):
        while self.i < len(self.toks) and self.toks[self.i][0] == "ws":
            self.i += 1
        t = self.toks[self.i] if self.i < len(self.toks) else ("end", "")
        self.i += 1
        return t

    def expect(self, v):
        t = self.next()
        if t[1] != v:
            raise ScilabSyntaxError(f"expected {v!r}, found {t[1] or 'the end'!r}")

    def enter(self):
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ScilabSyntaxError(f"nested deeper than {MAX_DEPTH}")

    def parse(self) -> Node:
        n = self.or_()
        if self.peek()[0] != "end":
            raise ScilabSyntaxError(f"unexpected {self.peek()[1]!r}")
        return n

    def _binary(self, ops, sub):
        self.enter()
        left = sub()
        while True:
            t = self.peek()
            if t[0] == "op" and t[1] in ops and not self._ws_splits():
                self.next()
                left = Node("bin", ops[t[1]], (left, sub()))
            else:
                break
        self.depth -= 1
        return left

    def _ws_splits(self) -> bool:
        """Inside [ ], ``[1 -2]`` is two elements: a space before a sign not followed by one."""
        if not self.in_matrix:
            return False
        j = self.i
        if j >= len(self.toks) or self.toks[j][0] != "ws":
            return False
        k = j + 1
        if k < len(self.toks) and self.toks[k][1] in "+-" and self.toks[k][0] == "op":
            return k + 1 < len(self.toks) and self.toks[k + 1][0] != "ws"
        return False

    def or_(self):
        return self._binary({"|": "or"}, self.and_)

    def and_(self):
        return self._binary({"&": "and"}, self.cmp)

    def cmp(self):
        return self._binary({"<": "<", "<=": "<=", ">": ">", ">=": ">=", "==": "==",
                             "~=": "!=", "<>": "!="}, self.add)

    def add(self):
        return self._binary({"+": "+", "-": "-"}, self.mul)

    def mul(self):
        return self._binary({"*": "*", ".*": "*", "/": "/", "./": "/"}, self.unary)

    def unary(self):
        self.enter()
        t = self.peek()
        if t[0] == "op" and t[1] in ("-", "+", "~"):
            self.next()
            n = Node("un", {"-": "-", "+": "+", "~": "not"}[t[1]], (self.unary(),))
        else:
            n = self.power()
        self.depth -= 1
        return n

    def power(self):
        base = self.atom()
        t = self.peek(skip_ws=not self.in_matrix)
        if t[0] == "op" and t[1] in ("^", ".^", "**"):
            self.next()
            # Scilab's ^ is left-associative and binds tighter than unary minus on its left;
            # 2^-1 is allowed
            t2 = self.peek()
            if t2[0] == "op" and t2[1] in "-+":
                self.next()
                expo = Node("un", t2[1], (self.atom(),))
            else:
                expo = self.atom()
            n = Node("bin", "**", (base, expo))
            while True:
                t = self.peek(skip_ws=not self.in_matrix)
                if t[0] == "op" and t[1] in ("^", ".^", "**"):
                    self.next()
                    n = Node("bin", "**", (n, self.atom()))
                else:
                    return n
        return base

    def atom(self):
        self.enter()
        t = self.next()
        kind, v = t
        if kind == "num":
            n = Node("num", float(v.replace("d", "e").replace("D", "e")))
        elif kind == "name":
            if self.peek(skip_ws=False)[1] == "(":
                self.next()
                args = []
                if self.peek()[1] != ")":
                    args.append(self.or_())
                    while self.peek()[1] == ",":
                        self.next()
                        args.append(self.or_())
                self.expect(")")
                if v not in FUNCTIONS:
                    raise ScilabSyntaxError(f"function '{v}' is not translated")
                n = Node("call", v, tuple(args))
            else:
                n = Node("name", v)
        elif v == "(":
            saved, self.in_matrix = self.in_matrix, 0
            n = self.or_()
            self.in_matrix = saved
            self.expect(")")
        elif v == "[":
            n = self.matrix()
        else:
            raise ScilabSyntaxError(f"unexpected {v or 'end'!r}")
        self.depth -= 1
        return n

    def matrix(self):
        rows, row = [], []
        self.in_matrix += 1
        while True:
            t = self.peek()
            if t[1] == "]":
                self.next()
                break
            if t[1] == ";":
                self.next()
                rows.append(row)
                row = []
                continue
            if t[1] == ",":
                self.next()
                continue
            if t[0] == "end":
                raise ScilabSyntaxError("unclosed '['")
            row.append(self.or_())
        self.in_matrix -= 1
        if row or not rows:
            rows.append(row)
        rows = [r for r in rows if r] or [[]]
        if len({len(r) for r in rows}) > 1:
            raise ScilabSyntaxError("rows of different lengths")
        return Node("matrix", None, tuple(tuple(r) for r in rows))


def parse(text: str) -> Node:
    return _Parser(text.strip()).parse()


_PREC = {"or": 1, "and": 2, "<": 4, "<=": 4, ">": 4, ">=": 4, "==": 4, "!=": 4, "+": 5, "-": 5,
         "*": 6, "/": 6, "un": 7, "**": 8}


def to_text(n: Node, rename=None, prec: int = 0) -> str:
    """blocksim expression text of ``n`` (scalars and names; a matrix must not appear inside
    arithmetic). ``rename`` maps Scilab names to blocksim names."""
    rename = rename or {}
    if n.kind == "num":
        v = n.value
        return repr(int(v)) if float(v).is_integer() and abs(v) < 1e15 else repr(v)
    if n.kind == "name":
        if n.value in CONSTANTS:
            return CONSTANTS[n.value]
        if n.value.startswith("%"):
            raise ScilabSyntaxError(f"Scilab variable '{n.value}' is not translated")
        return rename.get(n.value, n.value)
    if n.kind == "call":
        return f"{FUNCTIONS[n.value]}({', '.join(to_text(a, rename) for a in n.args)})"
    if n.kind == "un":
        op = n.value
        inner = to_text(n.args[0], rename, _PREC["un"])
        s = f"not {inner}" if op == "not" else f"{op}{inner}"
        return f"({s})" if prec > _PREC["un"] or (op == "not" and prec > 0) else s
    if n.kind == "bin":
        op = n.value
        p = _PREC[op]
        right_p = p + 1 if op not in ("**",) else p
        left_p = p if op != "**" else p + 1
        s = f"{to_text(n.args[0], rename, left_p)} {op} {to_text(n.args[1], rename, right_p)}"
        return f"({s})" if prec > p else s
    if n.kind == "matrix":
        rows = n.args
        if len(rows) == 1 and len(rows[0]) == 1:
            return to_text(rows[0][0], rename, prec)
        raise ScilabSyntaxError("a matrix inside an expression is not translated")
    raise ScilabSyntaxError(f"cannot translate {n.kind}")


def to_value(text: str, rename=None):
    """A parameter's Scilab text as a blocksim value: a number, an expression text, a list
    (a row or a column), or a list of rows (a matrix). Raises ScilabSyntaxError.

    The text is read as Xcos's dialogs read it, inside brackets (``scicos_getvalue``
    evaluates ``[text]``), so ``0 1 -0.5 0.5`` is the vector ``[0 1 -0.5 0.5]`` and
    ``1 -2`` two elements, as in Scilab."""
    n = parse_value(text)
    return _value(n, rename)


def parse_value(text: str) -> Node:
    """A dialog value parsed as ``[text]`` (one element: that element itself)."""
    t = text.strip()
    if not t:
        raise ScilabSyntaxError("an empty value")
    n = _Parser("[" + t + "]").parse()
    if n.kind == "matrix" and len(n.args) == 1 and len(n.args[0]) == 1:
        return n.args[0][0]
    return n


def _value(n: Node, rename):
    if n.kind == "matrix":
        rows = [[_scalar(e, rename) for e in r] for r in n.args]
        if rows == [[]]:
            return []
        if len(rows) == 1:
            return rows[0] if len(rows[0]) != 1 else rows[0][0]
        if all(len(r) == 1 for r in rows):
            return [r[0] for r in rows]
        return rows
    return _scalar(n, rename)


def _scalar(n: Node, rename):
    if n.kind == "matrix":
        raise ScilabSyntaxError("a matrix inside a matrix is not translated")
    if n.kind == "num":
        v = n.value
        return int(v) if float(v).is_integer() and abs(v) < 1e15 else v
    if n.kind == "un" and n.value == "-" and n.args[0].kind == "num":
        return -_scalar(n.args[0], rename)
    return to_text(n, rename)


def names_in(n: Node) -> set[str]:
    if n.kind == "name":
        return {n.value}
    out = set()
    for a in n.args:
        if isinstance(a, tuple):
            for e in a:
                out |= names_in(e)
        else:
            out |= names_in(a)
    return out


_ASSIGN = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=(?!=)\s*(.*)$")


def split_statements(script: list[str]) -> list[str]:
    """The statements of a context script: comments (``//``) removed, split at ``;`` and
    ``,`` outside brackets and parentheses."""
    if len(script) > MAX_CONTEXT_LINES:
        raise ScilabSyntaxError(f"a context of more than {MAX_CONTEXT_LINES} lines")
    stmts = []
    for line in script:
        if len(line) > MAX_LENGTH:
            raise ScilabSyntaxError(f"a context line longer than {MAX_LENGTH} characters")
        code = line.split("//", 1)[0]
        depth, cur = 0, ""
        for ch in code:
            if ch in "([":
                depth += 1
            elif ch in ")]":
                depth -= 1
            if ch in ";," and depth == 0:
                stmts.append(cur)
                cur = ""
            else:
                cur += ch
        stmts.append(cur)
    return [s.strip() for s in stmts if s.strip()]


def context_entries(script: list[str]) -> list[tuple[str, object]]:
    """``name = value`` statements of a context script, as (name, blocksim value)."""
    out = []
    for s in split_statements(script):
        m = _ASSIGN.match(s)
        if not m:
            raise ScilabSyntaxError(f"context statement {s!r} is not an assignment "
                                    "name = expression")
        out.append((m.group(1), to_value(m.group(2))))
    return out
