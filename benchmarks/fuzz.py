"""Fuzz the command line with hostile and careless input; print the cases tried and mishandled.

Mishandled: an exception that escapes ``blocksim``'s command line (a traceback for a user), an
exit code other than 0/1/2, or a message without ``error:``. The cases:

- ``mutate``: structural mutations of the shipped diagrams (a key deleted, a value replaced by
  junk of another type, a block type or a port renamed, a section emptied or duplicated),
  validated, and some run for a short time;
- ``text``: random text and bytes as a diagram file;
- ``expr``: random expressions as a context value and as a parameter;
- ``argv``: random command lines from the commands' own vocabulary;
- ``hostile``: the attacks of issue 13 with random sizes (deep nesting, alias bombs in any
  section, control characters anywhere, long and deep expressions, solver settings of every
  type, format versions, plugins from elsewhere).

    python benchmarks/fuzz.py --cases 2000 --seed 1

``tests/test_fuzz.py`` runs a fixed-seed part of the same generators in the test run.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import random
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
DIAGRAMS = [ROOT / "diagrams" / "skeleton.yaml", ROOT / "diagrams" / "mrac_master_slave.yaml"]
JUNK = [None, True, False, 0, -1, 1e308, -1e-320, float("nan"), "", "x", "1/0", "[", "{a: 1}",
        [], [1, "a"], {}, {"type": "gain"}, "é\u202e", "a" * 300, 10 ** 30, "-" * 50 + "1",
        "t < 1 and", "sin(", "__import__('os')", "().__class__", "1e-400", "inf", "-inf"]
WORDS = ["run", "validate", "blocks", "draw", "sweep", "cache", "--set", "--final-time",
         "--solver", "--engine", "--rtol", "--atol", "--max-step", "--out", "--plot",
         "--traceback", "--trust-code", "--grid", "--metric", "--markdown", "--diagram",
         "k=1", "T=0.02", "x", "0", "-1", "1e-300", "nan", "LSODA", "auto", "RK4", "compiled",
         "interpreted", "gain", "m=max(y)", "T=1,2", "="]


def call(argv) -> tuple[int | None, str, str | None]:
    """Run the command line in this process: (exit code, stderr, escaped exception)."""
    from blocksim import cli
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main([str(a) for a in argv])
    except BaseException as exc:  # noqa: BLE001 - what we look for
        if isinstance(exc, KeyboardInterrupt):
            raise
        return None, err.getvalue(), f"{type(exc).__name__}: {exc}"
    return code, err.getvalue(), None


def mishandled(code, err, escaped) -> str | None:
    if escaped:
        return "escaped: " + escaped[:200]
    if code not in (0, 1, 2):
        return f"exit code {code}"
    if "Traceback (most recent call last)" in err:
        return "traceback"
    if code and "error:" not in err:
        return f"exit {code} without an error message"
    return None


def mutate(data, rng: random.Random):
    """One random structural change of a loaded diagram (in place)."""
    paths = []

    def walk(node, path):
        paths.append(path)
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, path + (k,))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, path + (i,))
    walk(data, ())
    path = rng.choice(paths[1:])
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    key = path[-1]
    op = rng.random()
    if op < 0.25 and isinstance(parent, dict):
        del parent[key]
    elif op < 0.5:
        parent[key] = rng.choice(JUNK)
    elif op < 0.65 and isinstance(parent[key], str):
        s = parent[key]
        parent[key] = s[:rng.randrange(len(s) + 1)] + rng.choice(["", "x", ".", " -> ", ":"])
    elif op < 0.8:
        parent[key] = [parent[key]] * rng.randrange(0, 3)
    elif isinstance(parent, dict):
        parent[str(key) + "_" + rng.choice(["x", "2", ""])] = parent[key]
    else:
        parent[key] = {"type": rng.choice(["gain", "nope", "integrator", "clock"])}
    return data


def case(kind: str, rng: random.Random, folder: Path):
    f = folder / "d.yaml"
    if kind == "mutate":
        data = yaml.safe_load(rng.choice(DIAGRAMS).read_text())
        for _ in range(rng.randrange(1, 4)):
            data = mutate(data, rng)
        try:
            f.write_text(yaml.safe_dump(data, allow_unicode=True))
        except (yaml.YAMLError, ValueError):
            return None
        if rng.random() < 0.2:
            return ["run", f, "--final-time", "0.05", "--out", folder / "o", "--engine",
                    "interpreted"]
        return ["validate", f]
    if kind == "hostile":
        base = DIAGRAMS[0].read_text()
        pick = rng.randrange(7)
        if pick == 0:                                   # deep nesting
            n = rng.choice([10, 63, 65, 200, 2000])
            text = base + f"context:\n  deep: {'[' * n}1{']' * n}\n"
        elif pick == 1:                                 # an alias bomb, in some section
            sec = rng.choice(["context", "figures", "solver", "record", "x_unknown"])
            lines = [f"{sec}:", "  a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
            prev = "a"
            for k in "bcdefgh"[:rng.randrange(1, 8)]:
                lines.append(f"  {k}: &{k} [" + ", ".join([f"*{prev}"] * 10) + "]")
                prev = k
            text = base.replace("blocksim: 1\n", "blocksim: 1\n" + "\n".join(lines) + "\n")
        elif pick == 2:                                 # a control character anywhere
            i = rng.randrange(len(base))
            text = base[:i] + rng.choice(["\x00", "\x1b", "\x07", "\ufeff"]) + base[i:]
        elif pick == 3:                                 # a long or deep expression
            e = rng.choice(["-" * rng.randrange(50, 3000) + "1", "not " * rng.randrange(10, 4000)
                            + "1", "+".join(["1"] * rng.randrange(10, 20000)),
                            "(" * rng.randrange(10, 300) + "1" + ")" * rng.randrange(10, 300)])
            text = base.replace("blocksim: 1\n", f"blocksim: 1\ncontext:\n  e: '{e}'\n")
        elif pick == 4:                                 # solver settings of every type
            k = rng.choice(["start_time", "final_time", "max_step", "step", "rtol", "atol",
                            "first_step", "time_tolerance", "method"])
            v = rng.choice(["null", "true", "0/0", "1/0", "10**400", "5e-324", "-1", "[]",
                            "{}", "'x'", "nan", ".inf"])
            text = base.rstrip() + f"\nsolver: {{{k}: {v}}}\n" if "solver:" not in base \
                else base.replace("solver:", f"solver:\n  {k}: {v}\nsolver_old:", 1)
        elif pick == 5:                                 # the format version
            text = base.replace("blocksim: 1", "blocksim: " + rng.choice(
                ["true", "'1'", "1.0", "2", "null", "[1]"]))
        else:                                           # a plugin from elsewhere
            text = base.replace("blocksim: 1\n", "blocksim: 1\nplugins: [" + rng.choice(
                ["/etc/passwd", "../x.py", "/nonexistent.py", "'this:Foo'", "[]"]) + "]\n")
        f.write_text(text)
        return rng.choice([["validate", f], ["run", f, "--final-time", "0.01", "--out",
                                             folder / "o", "--engine", "interpreted"]])
    if kind == "text":
        raw = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 200)))
        f.write_bytes(rng.choice([raw, b"blocksim: 1\n" + raw]))
        return ["validate", f]
    if kind == "expr":
        alphabet = "0123456789tuxk+-*/%()[], .<>=!andornotifelsesinlogexpabsmaxmin_e'\""
        e = "".join(rng.choice(alphabet) for _ in range(rng.randrange(1, 40)))
        f.write_text(yaml.safe_dump({"blocksim": 1, "context": {"k": e}, "blocks": {
            "s": {"type": "signal", "expr": e}, "c": {"type": "constant", "value": "k"}}}))
        return rng.choice([["validate", f], ["run", f, "--final-time", "0.01", "--out",
                                             folder / "o", "--engine", "interpreted"]])
    words = [rng.choice(WORDS + [str(f)]) for _ in range(rng.randrange(0, 6))]
    f.write_text(DIAGRAMS[0].read_text())
    if words and words[0] in ("run", "validate", "draw"):
        words.insert(1, str(f))
        words += ["--out", str(folder / "o")] if words[0] == "run" else []
    return words


KINDS = ("mutate", "text", "expr", "argv", "hostile")


def fuzz(cases: int, seed: int, kinds=KINDS, budget_s: float | None = None):
    """Returns (tried, [(kind, argv, problem)])."""
    rng = random.Random(seed)
    bad, tried = [], 0
    t_end = time.monotonic() + budget_s if budget_s else None
    with tempfile.TemporaryDirectory() as d, contextlib.chdir(d):   # (files go there)
        for _ in range(cases):
            if t_end and time.monotonic() > t_end:
                break
            kind = kinds[tried % len(kinds)]
            folder = Path(d) / str(tried)
            folder.mkdir()
            argv = case(kind, rng, folder)
            tried += 1
            if argv is None:
                continue
            problem = mishandled(*call(argv))
            if problem:
                text = (folder / "d.yaml").read_bytes()[:300] if (folder / "d.yaml").exists() else b""
                bad.append((kind, [str(a) for a in argv], problem, text))
    return tried, bad


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    import warnings
    warnings.simplefilter("ignore")
    t0 = time.perf_counter()
    tried, bad = fuzz(args.cases, args.seed)
    for kind, a, problem, text in bad[:30]:
        print(f"MISHANDLED [{kind}] {' '.join(a[:6])}: {problem}\n    {text[:160]!r}")
    print(f"{tried} cases tried in {time.perf_counter() - t0:.1f} s, {len(bad)} mishandled")
    print(f"RESULT cases={tried} mishandled={len(bad)} seed={args.seed}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
