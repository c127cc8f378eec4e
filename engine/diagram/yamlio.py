"""YAML reading that remembers where every value came from.

PyYAML's safe loader, changed in two ways: mappings and sequences come back as
:class:`LMap` / :class:`LSeq` that record the line (1-based) of the node and of each key or item,
and a duplicated key in a mapping is an error (plain PyYAML keeps the last one silently, which
would let a diagram define the same block twice without anybody noticing).

libyaml's parser reads the file when PyYAML has it (:class:`_CLoader`, the same constructors
and resolvers); a file it refuses is read again by the pure-Python parser, so that what is
accepted and every error message are the pure-Python reader's.
"""
from __future__ import annotations

import yaml

from blocksim.engine.errors import DiagramError, Problem, Where


class LMap(dict):
    """A dict that knows the line of itself (``line``) and of each key (``lines[key]``)."""

    line: int | None = None

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.lines: dict = {}

    def line_of(self, key) -> int | None:
        return self.lines.get(key, self.line)


class LSeq(list):
    """A list that knows the line of itself (``line``) and of each item (``lines[i]``)."""

    line: int | None = None

    def __init__(self, *a):
        super().__init__(*a)
        self.lines: list = []

    def line_of(self, i) -> int | None:
        return self.lines[i] if 0 <= i < len(self.lines) else self.line


class _Loader(yaml.SafeLoader):
    """The pure-Python reader: its error messages name what it found (libyaml's do not)."""


def _construct_mapping(loader, node, deep=False):
    n_explicit = sum(1 for k, _ in node.value if k.tag != "tag:yaml.org,2002:merge")
    loader.flatten_mapping(node)       # pairs merged in by `<<: *anchor` come first
    n_merged = len(node.value) - n_explicit
    m = LMap()
    m.line = node.start_mark.line + 1
    from_merge: set = set()            # keys an explicit key may override
    for i, (key_node, value_node) in enumerate(node.value):
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise DiagramError(Problem(Where(loader.name, key_node.start_mark.line + 1),
                                       f"a mapping key must be a plain value, got {key!r}"))
        if i >= n_merged and key in m and key not in from_merge:
            raise DiagramError(Problem(
                Where(loader.name, key_node.start_mark.line + 1),
                f"duplicate key '{key}' (first defined at line {m.lines[key]})"))
        if i < n_merged:
            from_merge.add(key)
        else:
            from_merge.discard(key)
        m[key] = loader.construct_object(value_node, deep=True)
        m.lines[key] = key_node.start_mark.line + 1
    return m


def _construct_sequence(loader, node, deep=False):
    s = LSeq()
    s.line = node.start_mark.line + 1
    for child in node.value:
        s.append(loader.construct_object(child, deep=True))
        s.lines.append(child.start_mark.line + 1)
    return s


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)

# YAML 1.1 reads `on`, `off`, `yes`, `no` as booleans (so `record: {on: clk}` would have the
# key True). Follow YAML 1.2: only true/false are booleans.
# It also reads `1:30` as the base-60 integer 90: follow YAML 1.2 for integers too.
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag not in ("tag:yaml.org,2002:bool",
                                                  "tag:yaml.org,2002:int")]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:int",
    __import__("re").compile(r"^(?:[-+]?(?:0|[1-9][0-9_]*)|0x[0-9a-fA-F_]+|0o[0-7_]+)$"),
    list("-+0123456789"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:bool",
                              __import__("re").compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                              list("tTfF"))

# YAML 1.1 reads "1e-4" as a string (it wants "1.0e-4"); engineers write 1e-4, so accept it.
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    __import__("re").compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+][0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", __import__("re").X),
    list("-+0123456789."))


#: limits on what a file may make the reader build (docs/diagram-format.md): nesting depth,
#: and nodes counted with every alias expanded (a "billion laughs" file is a few lines whose
#: aliases expand to 10^9 values)
MAX_DEPTH = 64
MAX_NODES = 1_000_000


def _check_size(root, filename: str) -> None:
    """Refuse a document nested deeper than MAX_DEPTH or larger than MAX_NODES nodes once its
    aliases are expanded (walked without recursion, stopping at the limit)."""
    stack, seen = [(root, 1)], 0
    while stack:
        node, depth = stack.pop()
        seen += 1
        if seen > MAX_NODES:
            line = node.start_mark.line + 1
            raise DiagramError(Problem(Where(filename, line), (
                f"the file expands to more than {MAX_NODES:,} YAML values (aliases "
                "repeating aliases?); blocksim reads at most that many")))
        if depth > MAX_DEPTH:
            raise DiagramError(Problem(Where(filename, node.start_mark.line + 1), (
                f"the YAML is nested more than {MAX_DEPTH} levels deep here; blocksim "
                f"reads at most {MAX_DEPTH}")))
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                stack.append((k, depth + 1))
                stack.append((v, depth + 1))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((v, depth + 1) for v in node.value)


class _CLoader(getattr(yaml, "CSafeLoader", _Loader)):
    """The same reader with libyaml's parser (5-10x faster: 0.1 s of the paper's warm run on a
    slow host); the constructors and resolvers are the pure-Python reader's."""


_CLoader.yaml_constructors = _Loader.yaml_constructors
_CLoader.yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers


def load_yaml(text: str, filename: str) -> object:
    """Parse YAML text; syntax errors become a :class:`DiagramError` naming file and line.
    libyaml reads it; a file it refuses is read again by the pure-Python reader, whose
    verdict (and message, which names what it found) stands."""
    if _CLoader is not _Loader:
        try:
            return _read(_CLoader, text, filename)
        except (yaml.YAMLError, RecursionError):
            pass
    return _load_py(text, filename)


def _read(cls, text: str, filename: str) -> object:
    loader = cls(text)               # (the reader refuses control characters here)
    try:
        loader.name = filename
        node = loader.get_single_node()
        if node is None:
            return None
        _check_size(node, filename)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _load_py(text: str, filename: str) -> object:
    try:
        return _read(_Loader, text, filename)
    except yaml.reader.ReaderError as exc:
        pos = exc.position if isinstance(exc.position, int) else 0
        line = text.count("\n", 0, pos) + 1
        col = pos - (text.rfind("\n", 0, pos) + 1) + 1
        ch = exc.character if isinstance(exc.character, int) else ord(str(exc.character)[:1] or "?")
        raise DiagramError(Problem(Where(filename, line), (
            f"the file holds the control character U+{ch:04X} at column {col}: YAML allows "
            "no NUL, ESC or other control characters (a binary file, or a bad paste?)"))) from None
    except yaml.MarkedYAMLError as exc:
        line, msg = _syntax_error(exc, text)
        raise DiagramError(Problem(Where(filename, line), f"YAML syntax error: {msg}")) from None
    except yaml.YAMLError as exc:
        raise DiagramError(Problem(Where(filename), f"YAML error: {exc}")) from None
    except RecursionError:
        raise DiagramError(Problem(Where(filename), (
            f"the YAML is nested too deeply to read; blocksim reads at most {MAX_DEPTH} "
            "levels"))) from None


#: ``key:value`` without the space YAML needs after the colon (``method:RK4``)
_NO_SPACE = __import__("re").compile(r"^\s*(?:-\s+)?([A-Za-z_][\w.]*):([^\s:/\\][^#]*)")


def _syntax_error(exc, text: str) -> tuple[int | None, str]:
    """The line and the message of PyYAML's syntax error, with its column and, for the
    mistakes people make, the usual fix: a tab (indent with spaces), a missing space after a
    colon, a quote never closed."""
    mark = exc.problem_mark or exc.context_mark
    line = mark.line + 1 if mark else None
    col = f" (column {mark.column + 1})" if mark else ""
    problem = exc.problem or str(exc)
    msg = f"{exc.context}, {problem}" if exc.context else problem
    lines = text.splitlines()
    if "'\\t'" in problem or "\t" in problem:
        return line, (f"a tab{col}: indent with spaces (YAML allows no tabs in its "
                      "indentation)")
    if "quoted scalar" in (exc.context or "") and exc.context_mark is not None:
        cm = exc.context_mark
        return cm.line + 1, (f"a quote opened here (column {cm.column + 1}) is never "
                             "closed: end the text with the same quote on this line")
    if "mapping values are not allowed" in problem or "could not find expected ':'" in \
            problem:
        for k in range(min(line or 1, len(lines)) - 1, max(-1, (line or 1) - 4), -1):
            m = _NO_SPACE.match(lines[k])
            if m:
                return k + 1, (f"a missing space after a colon (column {m.end(1) + 1}): "
                               f"write '{m.group(1)}: {m.group(2).strip()}' (YAML reads "
                               f"'{m.group(1)}:{m.group(2).strip()}' as one text, then "
                               f"finds: {problem}, line {line}{col})")
    return line, msg + col


def colon_hint(key, value=None) -> str:
    """`` (a missing space after a colon? write 'type: sine')`` for a key that YAML read with
    a colon inside because the space after it is missing (``{type:sine}``; ``value``, the
    value YAML then found, is written back after it), else ``""``."""
    if isinstance(key, str) and ":" in key:
        k, _, v = key.partition(":")
        rest = f": {value}" if isinstance(value, (str, int, float)) else ""
        return f" (a missing space after a colon? write '{k}: {v.strip()}{rest}')"
    return ""


def value_of_text(text: str):
    """A value given on the command line (``--set NAME=VALUE``) read as the same text in a
    diagram file would be: a YAML number, boolean or list of numbers (``false``, ``2.5``,
    ``[1, 2]``, as a tuple), else the text itself, an expression of the context (``2*T``)."""
    try:
        v = load_yaml(text, "--set")
    except DiagramError:
        return text
    if isinstance(v, (bool, int, float)) or (isinstance(v, list) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        return tuple(v) if isinstance(v, list) else v
    return text
