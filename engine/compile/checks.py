"""Checks of a user's block code before anything runs, the same for both engines.

- **A compute function that returns a value** (the habit of most Python simulators:
  ``return f``) is refused: blocksim reads what the function writes into its last argument
  and would ignore the value, so the output would stay 0 and the run say ``ok``. Found in
  the function's bytecode (every ``return`` that is not ``return`` / ``return None``), so
  each path counts, not only the one a call takes.
- **A plugin's declared sizes** (its initial continuous and discrete state, its number of
  zero-crossing surfaces, its ports) **against what its functions index**: each function of
  a block outside blocksim is called once, as Python, at the start of the run (the initial
  states, every input 0, the parameters' values, on copies): one that reads or writes past
  a port, a state or its surfaces (an ``IndexError``), that names a port, a parameter or a
  global that does not exist (``AttributeError``, ``NameError``), that assigns a port instead
  of writing into it (``y.F = f``), that uses an array as a number (``math.tanh(u.qd)``), or
  that leaves an entry of
  ``dx`` or ``g`` unwritten (a state or a surface the block declares but never computes), is
  refused with the block, its file and line. A call that raises anything else proves nothing here
  (an input of 0 may be outside the law's domain) and is left to the run, whose bounds
  checks (engine/native/jit.py) and Python run catch what this does not reach.
"""
from __future__ import annotations

import dis
import functools
import os
import warnings

import numpy as np

from blocksim.engine.block.records import record

#: numpy's words for an array where a number was meant (``math.tanh(u.qd)``, ``y.F[0] =
#: u.qd``): the same mistake whatever the inputs
_ARRAY_AS_NUMBER = ("only 0-dimensional arrays can be converted",
                    "only length-1 arrays can be converted",
                    "setting an array element with a sequence")
#: what each compute function writes, for the messages
_INTO = {"outputs": "the output ports: y.<port>[i] = ...",
         "state_outputs": "the output ports: y.<port>[i] = ...",
         "derivatives": "dx: dx[i] = ...", "update": "x and z, in place: z[i] = ...",
         "zero_crossings": "g: g[i] = ...", "select_modes": "z, in place: z[i] = ..."}


@functools.lru_cache(maxsize=4096)
def return_line(fn) -> int | None:
    """The line of a ``return`` with a value in ``fn`` (None: it returns nothing)."""
    try:
        ins = list(dis.get_instructions(fn))
    except TypeError:
        return None
    line = getattr(fn, "__code__", None) and fn.__code__.co_firstlineno
    prev = None
    for i in ins:
        if i.starts_line is not None:
            line = i.starts_line
        if i.opname == "RETURN_VALUE" and not (prev is not None and prev.opname == "LOAD_CONST"
                                                and prev.argval is None):
            return line
        if i.opname == "RETURN_CONST" and i.argval is not None:
            return line
        prev = i
    return None


def return_problem(name: str, fn) -> str | None:
    """Why the compute function ``name`` must not return a value, or None."""
    fn = getattr(fn, "py_func", fn)
    line = return_line(fn)
    if line is None:
        return None
    return (f"{name}() returns a value ({where(fn, line)}): blocksim ignores what a compute "
            f"function returns; write into {_INTO[name]} (docs/compose-a-block.md)")


def where(fn, line: int | None = None) -> str:
    code = fn.__code__
    return f"{os.path.abspath(code.co_filename)}:{line or code.co_firstlineno}"


def _frame(exc: BaseException) -> str:
    """`` at file:line`` of the compute function's line where ``exc`` came from, and of the
    innermost line in a user's file when that is in a helper it called ('' if none)."""
    import traceback
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    mine = [fr for fr in traceback.extract_tb(exc.__traceback__)
            if fr.lineno and not os.path.abspath(fr.filename).startswith(here + os.sep)]
    if not mine:
        return ""
    first, last = mine[0], mine[-1]
    text = f" at {os.path.abspath(first.filename)}:{first.lineno}"
    if last is not first:
        text += f" (in {last.name}(), at {os.path.abspath(last.filename)}:{last.lineno})"
    return text


def probe_problem(blk, fns, x0: np.ndarray, z0: np.ndarray, t0: float) -> str | None:
    """Call each of ``blk``'s compute functions once as Python at the start (see the module
    docstring); the first problem found, or None."""
    sizes = blk.sizes
    try:
        u = record([i.name for i in blk.inputs])(
            *[np.zeros(sizes.get(i.name, 1)) for i in blk.inputs])
        p = _numbers(blk)
        nzc = int(blk.n_zero_crossings)
    except Exception:  # noqa: BLE001 - (its sizes or numbers are reported elsewhere)
        return None

    def y():
        return record([o.name for o in blk.outputs_])(
            *[np.full(sizes.get(o.name, 1), np.nan) for o in blk.outputs_])

    calls = []
    if fns.outputs is not None and not blk.history_inputs:
        calls.append(("outputs", lambda: fns.outputs(t0, x0.copy(), z0.copy(), u, p, y()),
                      None))
    if fns.state_outputs is not None:
        calls.append(("state_outputs",
                      lambda: fns.state_outputs(t0, x0.copy(), z0.copy(), p, y()), None))
    if fns.derivatives is not None and x0.size:
        dx = _unwritten(x0.size)
        if fns.derivatives_use_outputs:
            yy = record([o.name for o in blk.outputs_])(
                *[np.zeros(sizes.get(o.name, 1)) for o in blk.outputs_])
            call = (lambda: fns.derivatives(t0, x0.copy(), z0.copy(), u, p, yy, dx))
        else:
            call = (lambda: fns.derivatives(t0, x0.copy(), z0.copy(), u, p, dx))
        calls.append(("derivatives", call, ("dx", dx, "its continuous state",
                                            "initial_continuous_state")))
    if fns.zero_crossings is not None and nzc:
        g = _unwritten(nzc)
        calls.append(("zero_crossings",
                      lambda: fns.zero_crossings(t0, x0.copy(), z0.copy(), u, p, g),
                      ("g", g, "its surfaces", "n_zero_crossings")))
    if fns.select_modes is not None and nzc:
        calls.append(("select_modes", lambda: fns.select_modes(
            t0, x0.copy(), z0.copy(), u, p, np.zeros(nzc, dtype=np.int64), True), None))
    if fns.update is not None:
        fired = tuple(True for _ in blk.event_inputs)
        calls.append(("update", lambda: fns.update(t0, x0.copy(), z0.copy(), u, p, fired),
                      None))
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        for name, call, out in calls:
            try:
                call()
            except IndexError as exc:
                return (f"{name}() reads or writes past an array it is given"
                        f"{_frame(exc)} (IndexError: {exc}), called at the start with its "
                        f"inputs 0; the sizes are {_sizes(blk, x0, z0, nzc)}")
            except (AttributeError, NameError) as exc:
                if "can't set attribute" in str(exc) or "has no setter" in str(exc):
                    return (f"{name}() assigns a port{_frame(exc)} ({exc}): write into its "
                            f"array, y.<port>[i] = ... (a port is a 1-D array)")
                return (f"{name}() raised {type(exc).__name__}{_frame(exc)}: {exc}, called "
                        f"at the start with its inputs 0 (u has the fields "
                        f"{', '.join(u._fields) or 'none'}, y {_fields(blk)}, p "
                        f"{', '.join(p._fields) or 'none'})")
            except (ValueError, TypeError) as exc:
                if not any(m in str(exc) for m in _ARRAY_AS_NUMBER):
                    continue            # (proves nothing: see the docstring)
                return (f"{name}() uses an array as a number{_frame(exc)} ({exc}): a port, "
                        f"a state and a vector parameter are 1-D arrays, take an element "
                        f"(u.<port>[0], x[i])")
            except Exception:  # noqa: BLE001 - proves nothing (see the docstring)
                continue
            if out is not None:
                arg, arr, what, decl = out
                miss = np.flatnonzero(arr.view(np.int64) == _MARK)
                if miss.size:
                    fn = getattr(getattr(fns, name), "py_func", getattr(fns, name))
                    return (f"{name}() ({where(fn)}) leaves {arg}[{', '.join(map(str, miss))}] "
                            f"unwritten, of the {arr.size} entries of {what} ({decl} "
                            f"declares {arr.size}): declare as many as it computes, and "
                            "write each")
    return None


#: the bits of a NaN no arithmetic makes (a quiet NaN with a payload): what an entry the
#: function did not write still holds (a NaN it computed, 0/0 from an input of 0, is another)
_MARK = np.int64(0x7FF8_DEAD_BEEF_0001)


def _unwritten(n: int) -> np.ndarray:
    return np.full(n, _MARK, dtype=np.int64).view(np.float64)


def _numbers(blk):
    from blocksim.engine.block.records import layout, python_record
    fields, P = layout(blk)
    return python_record(fields, P.copy())


def _fields(blk) -> str:
    return ", ".join(o.name for o in blk.outputs_) or "none"


def _sizes(blk, x0, z0, nzc) -> str:
    parts = [f"input {i.name}: {blk.sizes.get(i.name, 1)}" for i in blk.inputs]
    parts += [f"output {o.name}: {blk.sizes.get(o.name, 1)}" for o in blk.outputs_]
    parts += [f"x: {x0.size} (initial_continuous_state)", f"z: {z0.size} "
              "(initial_discrete_state)"]
    if nzc:
        parts.append(f"g: {nzc} (n_zero_crossings)")
    return ", ".join(parts)
