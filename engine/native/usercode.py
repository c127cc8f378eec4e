"""A user's block code, as the compiled engine meets it: which of its functions are a user's,
the plain helpers they call, the modules the compiled code depends on, and numba's reasons
for refusing it, trimmed to the user's line (numba-free: the key of a structure is computed
in runs that never import numba).

- **User code** is any function whose module is not part of blocksim (a plugin file, a
  ``module:Class`` block, an installed plugin package): it is compiled with bounds checks
  (engine/native/jit.py), and so is every glue function it is inlined into.
- **Helpers**: a plain module-level function that a compute function calls (``def
  clamp(v, lo, hi): ...`` next to the block class) is compiled too, as numba compiles an
  ``overload`` (:func:`engine.block.helpers.helper` does the same by hand): the Python run
  calls the plain function, the compiled run numba's compile of the same text. The
  functions a compute function reaches are found through the global names its code uses,
  recursively (:func:`helpers_of`).
- **Modules**: the files of a block's functions and of their helpers are part of the key
  of every structure that calls them (engine/native/codegen.py), so an edit of a plugin
  makes new keys for its structures and nothing else.
"""
from __future__ import annotations

import re
import types

#: modules whose functions numba knows already (its own implementations of numpy's and
#: math's), and blocksim's own (compiled as they are)
_KNOWN = ("numpy", "numba", "math", "cmath", "scipy", "blocksim", "builtins", "operator")


def is_user(fn) -> bool:
    """Whether ``fn`` (a compute function or a helper) is a user's code: its module is not
    blocksim's."""
    from blocksim.engine.block.registry import is_user_code
    return is_user_code(fn)


def is_user_module(mod: str) -> bool:
    """Whether the module named ``mod`` holds a user's code (generated source, ``<src>``,
    is blocksim's)."""
    return not (mod in ("blocksim", "<src>") or mod.startswith("blocksim."))


def _known(mod: str) -> bool:
    return mod.split(".")[0] in _KNOWN


def helpers_of(fn) -> list:
    """The plain Python functions ``fn`` calls through its module's globals, and those they
    call, outside blocksim, numpy, numba and the standard library's math: what numba must be
    told to compile (:func:`engine.native.jit.prepare`). In the order found; numba's own
    dispatchers and functions already given to numba (``@helper``) are not included."""
    out: list = []
    seen = {id(fn)}
    todo = [getattr(fn, "py_func", fn)]
    while todo:
        f = todo.pop()
        code = getattr(f, "__code__", None)
        glob = getattr(f, "__globals__", None)
        if code is None or glob is None:
            continue
        for name in _global_names(code):
            v = glob.get(name)
            if (isinstance(v, types.FunctionType) and id(v) not in seen
                    and not _known(v.__module__ or "") and not hasattr(v, "py_func")):
                seen.add(id(v))
                out.append(v)
                todo.append(v)
    return out


def _global_names(code) -> list[str]:
    """The global names a code object and the code objects nested in it may load."""
    names = list(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            names += _global_names(c)
    return names


def modules_of(fn) -> list[str]:
    """The modules ``fn`` and its helpers are defined in (their files are part of the keys
    of the code compiled from them)."""
    f = getattr(fn, "py_func", fn)
    mods = [f.__module__] + [h.__module__ for h in helpers_of(f)]
    return [m for m in dict.fromkeys(mods) if m]


def one_file(fn) -> bool:
    """Whether ``fn`` and every helper it reaches are in one file: numba's cache of a
    function is checked against its own file only, so a function whose helper lives in
    another file is compiled without it (an edit of the helper would leave it stale)."""
    f = getattr(fn, "py_func", fn)
    own = f.__code__.co_filename
    return all(h.__code__.co_filename == own for h in helpers_of(f))


# ---- numba's reasons --------------------------------------------------------------------
_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_FILE_LINE = re.compile(r'File "([^"]+)", line (\d+)')
_AT = re.compile(r" (?:at|Raised from) (\S+) \((\d+)\)")


def compile_errors() -> tuple:
    """The exceptions numba raises for code it does not compile: its errors, and the
    bytecode it refuses before typing (an f-string with a format spec), which is not one of
    them."""
    from numba.core.errors import NumbaError, UnsupportedBytecodeError
    return (NumbaError, UnsupportedBytecodeError)


def compile_failure(exc: BaseException, places) -> tuple[str, str | None, int | None, str]:
    """numba's refusal ``exc`` trimmed for a user: ``(reason, file, line, code)``: the first
    line of its explanation, the innermost place it names in one of the user's files
    (``places``: the absolute paths of the files of the diagram's user code), and the
    source line there ('' when numba shows none). ``file`` is None when numba names no
    place in the user's files."""
    text = _ANSI.sub("", str(exc))
    lines = [ln.rstrip() for ln in text.splitlines()]
    body = [ln.strip() for ln in lines if ln.strip()]
    reason = ""
    for i, ln in enumerate(body):
        if ln.startswith("Failed in ") or ln.startswith("- Resolution failure"):
            continue
        reason = ln
        if ln.endswith("found for signature:") and i + 1 < len(body):
            reason = ln[:-1].rstrip() + " " + body[i + 1].lstrip("> ").strip()
        break
    reason = re.sub(r"\s*Raised from \S+ \(\d+\)", "", reason)[:240]  # (the place: below)
    absolute = [(f, int(n)) for f, n in _AT.findall(text)]
    found: tuple[str | None, int | None] = (None, None)
    code = ""
    for k, ln in enumerate(lines):
        m = _FILE_LINE.search(ln)
        if not m:
            continue
        path = _resolve(m.group(1), int(m.group(2)), places, absolute)
        if path is None:
            continue
        found = (path, int(m.group(2)))
        code = ""
        for j in range(k + 1, min(k + 40, len(lines))):
            if lines[j].strip() == "^" or set(lines[j].strip()) == {"^"}:
                code = lines[j - 1].strip()
                break
            if _FILE_LINE.search(lines[j]) or not lines[j].strip():
                break
    if found[0] is None:        # (no file block: the "at file (line)" notes)
        for f, n in reversed(absolute):
            path = _resolve(f, n, places, absolute)
            if path is not None:
                found = (path, n)
                break
        if found[0] is not None:    # (no code shown by numba: the line itself)
            import linecache
            code = linecache.getline(found[0], found[1]).strip()
    return reason or type(exc).__name__, found[0], found[1], code


def _resolve(name: str, line: int, places, absolute) -> str | None:
    """The user's file that numba's ``name`` (often relative to the working folder) is."""
    import os
    for p in places:
        if os.path.abspath(name) == p:
            return p
    for f, n in absolute:           # (numba's notes give the absolute path of a place)
        if n == line and os.path.basename(f) == os.path.basename(name) and \
                os.path.abspath(f) in places:
            return os.path.abspath(f)
    for p in places:
        if p.endswith(os.sep + name.lstrip("./")):
            return p
    return None


def function_lines(fn) -> tuple[str, int, int]:
    """``(file, first, last)`` lines of ``fn``'s code."""
    f = getattr(fn, "py_func", fn)
    code = f.__code__
    last = code.co_firstlineno
    for c in _codes(code):
        for _, _, ln in c.co_lines():
            if ln is not None and ln > last:
                last = ln
    import os
    return os.path.abspath(code.co_filename), code.co_firstlineno, last


def _codes(code):
    yield code
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            yield from _codes(c)



#: the compute functions of a block, in the order a message names them
_FIELDS = ("outputs", "state_outputs", "derivatives", "update", "zero_crossings",
           "select_modes")


def refusal(exc: BaseException, model):
    """numba's refusal to compile a user's block code, as the error for the user: a
    :class:`~engine.errors.DiagramError` naming the diagram's line, the block, the function
    and its file and line, numba's reason and the line of code; None when ``exc`` is not a
    numba compile error about a user's code (it is then an error of another kind)."""
    try:
        errors = compile_errors()
    except ImportError:             # pragma: no cover - (numba is a dependency)
        return None
    if not isinstance(exc, errors):
        return None
    from blocksim.engine.block.records import functions_of
    from blocksim.engine.errors import DiagramError, Problem, Where
    owners = []                     # (file, first, last, block, what)
    for cb in model.blocks:
        fns = functions_of(cb.block)
        if fns.source:
            continue
        for f in _FIELDS:
            fn = getattr(fns, f)
            if fn is None or not is_user(fn):
                continue
            owners.append((*function_lines(fn), cb, f"{f}()"))
            for h in helpers_of(fn):
                owners.append((*function_lines(h), cb, f"{f}() through its helper "
                               f"{h.__name__}()"))
    if not owners:
        return None
    reason, path, line, code = compile_failure(exc, {o[0] for o in owners})
    if path is None:
        return None
    hits = [o for o in owners if o[0] == path and o[1] <= line <= o[2]] or \
        [o for o in owners if o[0] == path]
    cb, what = hits[0][3], hits[0][4]
    others = sorted({o[3].name for o in hits} - {cb.name})
    also = f" (and block{'s' if len(others) > 1 else ''} {', '.join(others)})" if others \
        else ""
    text = (f"numba cannot compile {what}{also}: {reason} (at {path}:{line}"
            + (f": `{code}`" if code else "") + "); the compiled engine takes numba's "
            "nopython subset (docs/compose-a-block.md, \"What the compiled engine "
            "compiles\"); --engine interpreted runs the block as Python")
    # (a block of a subsystem has its line in the subsystem's file: the block's name says
    # where it is)
    line_ = cb.line if "." not in cb.name else None
    return DiagramError(Problem(Where(model.diagram.path, line_, cb.name), text))
