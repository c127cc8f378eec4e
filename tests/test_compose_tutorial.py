"""docs/compose-a-block.md, run start to finish: every ``sh`` block is run (in a temporary
folder holding a copy of ``diagrams/``), every ``# file:`` block is written where it says, as
a newcomer following the tutorial would."""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "compose-a-block.md"
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def blocks():
    """(kind, text) of each fenced block, in order."""
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(DOC.read_text())]


def test_the_tutorial_has_commands_and_files():
    kinds = [k for k, _ in blocks()]
    assert kinds.count("sh") >= 6
    files = [t.splitlines()[0] for k, t in blocks() if k in ("yaml", "python")]
    assert files == ["# file: my/soft_coulomb.yaml", "# file: my/soft_coulomb.py",
                     "# file: my/compare.py", "# file: my/bristle_friction.py",
                     "# file: my/check_bristle.py", "# file: my/tissue_cutting.py"]


def test_the_worked_examples_are_the_files_in_examples():
    for name in ("bristle_friction.py", "tissue_cutting.py"):
        (text,) = [t for k, t in blocks() if t.startswith(f"# file: my/{name}\n")]
        assert text.split("\n", 1)[1] == (ROOT / "examples" / "plugins" / name).read_text()


def test_the_diff_shown_is_the_one_line_of_the_diagram():
    (diff,) = [t for k, t in blocks() if k == "diff"]
    minus = [ln[1:] for ln in diff.splitlines() if ln.startswith("-")]
    assert len(minus) == 1
    assert minus[0] in (ROOT / "diagrams" / "mrac_master_slave.yaml").read_text().splitlines()


@pytest.mark.slow
def test_every_command_of_the_tutorial_runs(tmp_path):
    shutil.copytree(ROOT / "diagrams", tmp_path / "diagrams")
    env = dict(os.environ)
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    outputs = []
    for kind, text in blocks():
        if kind in ("yaml", "python") and text.startswith("# file: "):
            rel = text.splitlines()[0][len("# file: "):].strip()
            target = tmp_path / rel
            assert target.parent.is_dir(), f"the tutorial writes {rel} before creating its folder"
            target.write_text(text)
            continue
        if kind != "sh":
            continue
        for line in text.splitlines():
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            cmd = shlex.split(line)
            assert cmd[0] in ("blocksim", "python", "mkdir", "sed"), line
            if cmd[0] == "python":
                cmd[0] = sys.executable
            proc = subprocess.run(line if cmd[0] == "sed" else cmd, shell=cmd[0] == "sed",
                                  cwd=tmp_path, env=env, capture_output=True, text=True,
                                  timeout=300)
            assert proc.returncode == 0, f"{line}\n{proc.stdout}\n{proc.stderr}"
            assert "Traceback" not in proc.stderr
            outputs.append((line, proc.stdout))
    # the diagram copies differ from the paper's in the tissue line only
    paper = (tmp_path / "diagrams" / "mrac_master_slave.yaml").read_text().splitlines()
    for name in ("mrac_expr", "mrac_sub", "mrac_py"):
        mine = (tmp_path / "my" / f"{name}.yaml").read_text().splitlines()
        changed = [i for i, (a, b) in enumerate(zip(paper, mine)) if a != b]
        assert len(mine) == len(paper) and len(changed) == 1
        assert mine[changed[0]].startswith("  tissue:")
    # the three ways agree, and differ from the paper's tissue
    assert (tmp_path / "my" / "compare.png").stat().st_size > 1000
    summary = next(out for line, out in outputs if line.startswith("python my/compare.py"))
    spread = float(re.search(r"differ by at most (\S+) rad", summary).group(1))
    assert spread <= 1e-9
    errs = dict(re.findall(r"^(runs/\w+): max \|qN - qS\| = (\S+) rad", summary, re.M))
    assert set(errs) == {"runs/paper", "runs/expr", "runs/sub", "runs/py"}
    assert float(errs["runs/paper"]) != pytest.approx(float(errs["runs/expr"]), rel=1e-6)
    listing = next(out for line, out in outputs if line.startswith("blocksim blocks soft"))
    assert "soft_coulomb" in listing and "vc" in listing
    # the worked example's closed-form check, on both engines
    check = next(out for line, out in outputs if line.startswith("python my/check_bristle"))
    assert check.count("largest error") == 2 and "compiled:" in check
