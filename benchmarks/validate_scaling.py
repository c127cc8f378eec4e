"""How the compile step (what ``blocksim validate`` runs) scales with the diagram's size.

A chain of gains driven by a sine, of 1,000 and 4,000 blocks, read and compiled in this
process (best of 3 each). The slope is (time at 4,000 / time at 1,000) / 4: 1 is linear, 4
quadratic (what sweeping every link once per block of the chain would give; the size
propagation follows a work list).

    python benchmarks/validate_scaling.py
"""
from __future__ import annotations

import time

import blocksim


def chain(n: int) -> str:
    lines = ["blocksim: 1", "blocks:", "  s: {type: sine}"]
    lines += [f"  g{i}: {{type: gain, gain: 1.0}}" for i in range(n)]
    lines += ["links:", "  - s.y -> g0.u"]
    lines += [f"  - g{i - 1}.y -> g{i}.u" for i in range(1, n)]
    return "\n".join(lines) + "\n"


def compile_time(n: int, repeat: int = 3) -> float:
    text = chain(n)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        blocksim.compile(blocksim.loads(text, path=f"chain{n}.yaml"))
        best = min(best, time.perf_counter() - t0)
    return best


def main():
    compile_time(50, 1)                      # (imports, the palette)
    small, large = 1000, 4000
    ts, tl = compile_time(small), compile_time(large)
    slope = (tl / ts) / (large / small)
    print(f"compile step, a chain of {small} blocks: {ts:.3f} s ({ts / small * 1e6:.0f} us per "
          f"block); {large} blocks: {tl:.3f} s ({tl / large * 1e6:.0f} us per block)")
    print(f"slope (1 = linear): {slope:.2f}")
    print(f"RESULT small_s={ts:.4g} large_s={tl:.4g} slope={slope:.3g}")


if __name__ == "__main__":
    main()
