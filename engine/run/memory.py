"""How much memory this process can still get, before a run or a study allocates.

Three limits apply on Linux, and the smallest decides: the address-space limit
(``RLIMIT_AS``, ``ulimit -v``, against the process's virtual size; ``RLIMIT_DATA`` likewise
against its data), the control group's limit (cgroup v2 ``memory.max`` or v1
``memory.limit_in_bytes``, against its usage less the page cache it can drop, at each level
of the hierarchy), and the memory the kernel says is available (``MemAvailable``). Where a
source cannot be read it is left out; with none, the answer is "unknown" (no limit assumed).

``BLOCKSIM_MEMORY`` (a size: ``500M``, ``2G``) replaces the answer: a test's or a careful
user's bound.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

_UNITS = {"": 1, "k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}


def size(n: float) -> str:
    """``n`` bytes for a message: ``2.29 GiB``, ``512 MiB``, ``48 KiB``."""
    for unit, k in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= k:
            return f"{n / k:.3g} {unit}"
    return f"{int(n)} bytes"


def parse_size(text: str) -> int:
    """``500M``, ``2G``, ``1.5g``, ``4096`` (bytes) as a number of bytes."""
    t = text.strip().lower().removesuffix("ib").removesuffix("b")
    unit = t[-1:] if t[-1:] in _UNITS and t[-1:] else ""
    try:
        return int(float(t[:len(t) - len(unit)]) * _UNITS[unit])
    except ValueError:
        raise ValueError(f"not a size: {text!r} (write e.g. 500M or 2G)") from None


@dataclass(frozen=True)
class Memory:
    """What this process can still allocate: ``bytes`` (the smallest of ``limits``, or None
    when nothing could be read), and each limit's headroom by name."""

    bytes: int | None
    limits: dict = field(default_factory=dict)

    def describe(self) -> str:
        if not self.limits:
            return "no limit found"
        return ", ".join(f"{name} {size(v)}" for name, v in self.limits.items())


def available() -> Memory:
    """The memory this process can still get (the module's docstring)."""
    forced = os.environ.get("BLOCKSIM_MEMORY")
    if forced:
        n = parse_size(forced)
        return Memory(n, {"BLOCKSIM_MEMORY": n})
    limits = {}
    status = _status()
    try:
        import resource
        for name, rlim, used in (("address space (ulimit -v)", resource.RLIMIT_AS, "VmSize"),
                                 ("data (ulimit -d)", resource.RLIMIT_DATA, "VmData")):
            soft = resource.getrlimit(rlim)[0]
            if soft != resource.RLIM_INFINITY and used in status:
                limits[name] = max(0, soft - status[used])
    except (ImportError, OSError, ValueError):
        pass
    cg = _cgroup_headroom()
    if cg is not None:
        limits["cgroup"] = cg
    meminfo = _meminfo()
    if "MemAvailable" in meminfo:
        limits["MemAvailable"] = meminfo["MemAvailable"]
    return Memory(min(limits.values()) if limits else None, limits)


def _kb_file(path: str) -> dict[str, int]:
    """``Key: 123 kB`` lines as bytes by key."""
    out = {}
    try:
        with open(path, encoding="ascii", errors="replace") as fh:
            for line in fh:
                key, _, rest = line.partition(":")
                parts = rest.split()
                if parts and parts[0].isdigit():
                    out[key.strip()] = int(parts[0]) * (1024 if parts[1:2] == ["kB"] else 1)
    except OSError:
        pass
    return out


def _status() -> dict[str, int]:
    return _kb_file("/proc/self/status")


def _meminfo() -> dict[str, int]:
    return _kb_file("/proc/meminfo")


def _read_int(path: str) -> int | None:
    try:
        with open(path, encoding="ascii") as fh:
            text = fh.read().strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _stat_value(path: str, keys) -> int:
    try:
        with open(path, encoding="ascii") as fh:
            for line in fh:
                k, _, v = line.partition(" ")
                if k in keys and v.strip().isdigit():
                    return int(v)
    except OSError:
        pass
    return 0


def _cgroup_headroom() -> int | None:
    """The smallest ``limit - (usage - inactive page cache)`` over this process's memory
    cgroup and its ancestors, or None without a limit."""
    try:
        with open("/proc/self/cgroup", encoding="ascii") as fh:
            lines = fh.read().splitlines()
        with open("/proc/self/mountinfo", encoding="ascii") as fh:
            mounts = fh.read().splitlines()
    except OSError:
        return None
    best = None
    for line in lines:
        hier, _, rest = line.partition(":")
        controllers, _, path = rest.partition(":")
        v2 = hier == "0" and controllers == ""
        if not v2 and "memory" not in controllers.split(","):
            continue
        for m in mounts:
            left, _, right = m.partition(" - ")
            fields, opts = left.split(), right.split()
            if len(fields) < 5 or not opts:
                continue
            if v2 and opts[0] != "cgroup2":
                continue
            if not v2 and (opts[0] != "cgroup" or "memory" not in opts[-1].split(",")):
                continue
            root, point = fields[3], fields[4]
            rel = os.path.relpath(path, root) if path.startswith(root) else None
            if rel is None:
                continue
            d = os.path.normpath(os.path.join(point, rel))
            while True:
                if v2:
                    limit = _read_int(os.path.join(d, "memory.max"))
                    usage = _read_int(os.path.join(d, "memory.current"))
                    cache = _stat_value(os.path.join(d, "memory.stat"), ("inactive_file",))
                else:
                    limit = _read_int(os.path.join(d, "memory.limit_in_bytes"))
                    usage = _read_int(os.path.join(d, "memory.usage_in_bytes"))
                    cache = _stat_value(os.path.join(d, "memory.stat"),
                                        ("total_inactive_file",))
                if limit is not None and usage is not None and limit < 2**62:
                    room = max(0, limit - max(0, usage - cache))
                    best = room if best is None else min(best, room)
                if os.path.normpath(d) == os.path.normpath(point):
                    break
                d = os.path.dirname(d)
    return best


__all__ = ["available", "Memory", "size", "parse_size"]
