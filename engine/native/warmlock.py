"""The warm-up's lock and status (numba-free, importing nothing of the engine): whether
`blocksim cache --warm`'s background stage is still building, waiting for it, and the lines
its builders write (engine/native/warmup.py builds; engine/native/jit.py waits).
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from blocksim.engine.native.paths import cache_dir


#: the methods by their codes in a loop's specialisation (aot.specialisation)
_METHODS = {0: "RK4", 1: "RK8", 2: "RK45", 4: "DOP853"}
#: the environment of the background stage's processes (engine/native/jit.py does not wait
#: for the warm-up it is part of)
WARMING = "BLOCKSIM_WARMING"


def lock_path() -> Path:
    return cache_dir() / "warm.lock"


def status_path() -> Path:
    return cache_dir() / "warm.status"


# ---- the background stage's lock ----------------------------------------------------------
def busy() -> bool:
    """Whether a background warm-up holds the lock (is still building)."""
    try:
        import fcntl
        fh = open(lock_path(), "r")
    except (ImportError, OSError):
        return False
    try:
        fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except OSError:
        return True
    finally:
        fh.close()


def wait(say=None) -> None:
    """Until no background warm-up holds the lock; ``say(text)`` once, when it must wait."""
    try:
        import fcntl
        fh = open(lock_path(), "r")
    except (ImportError, OSError):
        return
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_SH | fcntl.LOCK_NB)
            return
        except OSError:
            pass
        if say is not None:
            say(_waiting_text())
        fcntl.flock(fh, fcntl.LOCK_SH)
    finally:
        fh.close()


def _waiting_text() -> str:
    running = [_label(e["what"]) for e in _running(read_status())]
    doing = f" (now: {', '.join(running)})" if running else ""
    return ("waiting for `blocksim cache --warm`'s background stage to finish compiling the "
            f"engine{doing}; it would otherwise be compiled twice")


def wait_for_warmup() -> None:
    """What a process about to compile with numba does first (engine/native/jit.py): wait
    for a background warm-up (it compiles the same), saying so on stderr."""
    if os.environ.get(WARMING) == "1":
        return
    wait(lambda text: print(f"note: {text}", file=sys.stderr, flush=True))


# ---- status ---------------------------------------------------------------------------------
def read_status() -> list[dict]:
    try:
        text = status_path().read_text()
    except OSError:
        return []
    out = []
    for line in text.splitlines():
        try:
            out.append(json.loads(line))
        except ValueError:
            continue
    return out


def event(kind: str, what: str, **more) -> None:
    """A line of the status file (as aot_build.progress writes them)."""
    path = os.environ.get("BLOCKSIM_WARM_STATUS") or str(status_path())
    line = json.dumps({"event": kind, "what": what, "t": time.time(), "pid": os.getpid(),
                       **more}) + "\n"
    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line.encode())
        finally:
            os.close(fd)
    except OSError:
        pass


def _running(events) -> list[dict]:
    started = {}
    for e in events:
        if e.get("event") == "start":
            started[e["what"]] = e
        elif e.get("event") == "done":
            started.pop(e["what"], None)
    return list(started.values())


_NAMES: dict[str, str] = {}        # structure key -> the diagram's file name (labels)


def _kind(what: str) -> str:
    if what.startswith("loop-c"):
        return "loop-spec"
    if what.startswith("glue-"):
        return "glue"
    if what.startswith("numba-glue-"):
        return "numba-glue"
    return what


def _label(what: str) -> str:
    if what == "loop-general":
        return "the engine's loop (ahead of time)"
    if what.startswith("loop-c"):
        code = int(what[6:].split(".")[1])
        return f"the loop specialised to {_METHODS.get(code, 'a configuration')}"
    if what == "glue-table":
        return "the table glue"
    if what.startswith("glue-"):
        return f"{_NAMES.get(what[5:], 'a diagram')}'s glue"
    if what.startswith("numba-glue-"):
        return f"{what[11:]} through numba"
    return {"formatter": "the CSV writer", "table": "the table glue",
            "adapters": "the table glue's calls", "numba-loop": "the loop through numba",
            "rows": "a study's rows", "bytecode": "blocksim's bytecode"}.get(what, what)
