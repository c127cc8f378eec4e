"""Messages that point at the cause: the algebraic loop (the same text whatever the hash seed,
the block that closes it, the palette's real loop breakers), a bad value where it came from
(the context's line, ``--set``, ``set=``), YAML syntax errors with their column and the usual
fix, a link written reversed."""
from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
import textwrap

import pytest

import blocksim
from blocksim.cli import main as cli_main
from blocksim.engine.errors import DiagramError

#: a PI as a discrete state space with D = Kp (direct feedthrough), in a back-calculation
#: loop through the saturation: err -> pi -> aw -> kt -> err, among other blocks (with the
#: loop a small part of the graph, networkx's cycle started at a block that changed with
#: PYTHONHASHSEED: kt, sat, pi, aw or err)
LOOP = """\
blocksim: 1
context: {Kp: 0.2, Ki: 5, Ts: 1e-3}
blocks:
  ref:   {type: step, time: 0.1}
  clk:   {type: clock, period: Ts}
  err:   {type: sum, signs: +-+}
  pi:    {type: discrete_state_space, A: 1, B: Ts, C: Ki, D: Kp}
  sat:   {type: saturation, upper: 12, lower: -12}
  aw:    {type: sum, signs: +-}
  kt:    {type: gain, gain: 1}
  motor: {type: transfer_function, num: [1], den: [0.5, 1]}
{extra}links:
  - ref.y -> err.u1
  - motor.y -> err.u2
  - kt.y -> err.u3
  - err.y -> pi.u
  - pi.y -> sat.u
  - sat.y -> aw.u1
  - pi.y -> aw.u2
  - aw.y -> kt.u
  - sat.y -> motor.u
{extra_links}events:
  - clk -> pi
solver: {final_time: 1}
"""


def loop_text():
    return LOOP.replace("{extra}", "".join(f"  g{k}: {{type: gain}}\n" for k in range(12))) \
        .replace("{extra_links}", "".join(f"  - motor.y -> g{k}.u\n" for k in range(12)))


def problems(text, **kw):
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(blocksim.loads(textwrap.dedent(text), path="d.yaml"), **kw)
    return [str(p) for p in exc.value.problems]


def cli_errors(args) -> list[str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert cli_main(args) == 2
    return err.getvalue().splitlines()


def test_the_loop_message_is_the_same_under_two_hash_seeds_and_names_the_block_closing_it(
        tmp_path):
    f = tmp_path / "pi.yaml"
    f.write_text(loop_text())
    outs = []
    for seed in ("0", "1"):       # (seed 0 started the cycle at kt, seed 1 at sat)
        p = subprocess.run([sys.executable, "-m", "blocksim.cli", "validate", str(f)],
                           capture_output=True, text=True,
                           env=dict(os.environ, PYTHONHASHSEED=seed))
        assert p.returncode == 2
        outs.append(p.stderr)
    assert outs[0] == outs[1]
    msg = outs[0]
    assert msg.count("error:") == 1
    assert msg.startswith(f"error: {f}:7: block 'pi': algebraic loop")   # (pi's line)
    assert "pi.y -> aw.u2 -> aw.y -> kt.u -> kt.y -> err.u3 -> err.y -> pi.u -> pi.y" in msg
    assert "Block 'pi' (discrete_state_space) closes it: it has a state" in msg
    assert "its output y follows its input u at the same instant" in msg
    for name in ("unit_delay", "time_delay", "integrator", "transfer_function"):
        assert name in msg
    assert "memory" not in msg


def test_a_loop_of_blocks_without_state_says_every_block_passes_its_input_through():
    (p,) = problems("""
        blocksim: 1
        blocks:
          c: {type: constant}
          s: {type: sum}
          g: {type: gain, gain: 0.5}
        links:
          - c.y -> s.u1
          - g.y -> s.u2
          - s.y -> g.u
        """)
    assert p.startswith("d.yaml:5: block 's': algebraic loop")
    assert "s.y -> g.u -> g.y -> s.u2 -> s.y. Every block on it passes its input" in p


MOTOR = """\
blocksim: 1
context:
  V: 12
  R: {R}
  Ts: {Ts}
blocks:
  clk:   {{type: clock, period: Ts}}
  v:     {{type: constant, value: V}}
  zero:  {{type: constant, value: 0}}
  motor: {{type: dc_motor, R: R, m: 0}}
links:
  - v.y -> motor.U
  - zero.y -> motor.Q_ext
solver: {{final_time: 1}}
"""


@pytest.mark.parametrize("R, Ts, line, name, block, param", [
    (-2, 1e-3, 4, "R", "motor", "R: R"), (2, 0, 5, "Ts", "clk", "period: Ts")])
def test_a_bad_value_from_the_context_points_at_the_context_line(R, Ts, line, name, block,
                                                                 param):
    (p,) = problems(MOTOR.format(R=R, Ts=Ts))
    assert p.startswith(f"d.yaml:{line}: block '{block}': parameter")
    assert f"the value of context '{name}' at line {line}" in p
    assert f"line {10 if block == 'motor' else 7} reads {param}" in p


def test_a_bad_value_from_set_points_at_the_option(tmp_path):
    f = tmp_path / "m.yaml"
    f.write_text(MOTOR.format(R=2, Ts=1e-3))
    (line,) = cli_errors(["validate", str(f), "--set", "R=-2"])
    assert line.startswith(f"error: {f}: block 'motor': parameter 'R' must be > 0, got -2")
    assert "the value of --set R=-2; line 10 reads R: R" in line
    (line,) = cli_errors(["validate", str(f), "--set", "Ts=0"])
    assert f"{f}: block 'clk'" in line and "--set Ts=0; line 7 reads period: Ts" in line
    # the Python API's set= says so, on a diagram and on a compiled model alike
    with pytest.raises(DiagramError, match=r"the value of set=\{'R': -2\}; line 10"):
        blocksim.compile(f, set={"R": -2})
    with pytest.raises(DiagramError, match=r"the value of set=\{'R': -2\}; line 10"):
        blocksim.compile(f).run(set={"R": -2})
    with pytest.raises(DiagramError, match=r"set=\{'Rr': -2\}: no context entry 'Rr' "
                                           r"\(did you mean 'R'\?\)"):
        blocksim.compile(f).run(set={"Rr": -2})


@pytest.mark.parametrize("text, where, says", [
    ("blocksim: 1\nblocks:\n\tsrc: {type: sine}\n", "d.yaml:3:",
     ["a tab (column 1): indent with spaces"]),
    ("blocksim: 1\nblocks:\n  src: {type: sine}\n    \tg: {type: gain}\n", "d.yaml:4:",
     ["a tab (column 5): indent with spaces"]),
    ("blocksim: 1\nsolver:\n  method:RK4\n  final_time: 1\nblocks:\n  s: {type: sine}\n",
     "d.yaml:3:", ["a missing space after a colon (column 9): write 'method: RK4'"]),
    ("blocksim: 1\nblocks:\n  src: {type:sine}\n", "d.yaml:3:",
     ["missing 'type'", "a missing space after a colon? write 'type: sine'"]),
    ("blocksim: 1\nblocks:\n  src:{type: sine}\n", "d.yaml:3:",
     ["a missing space after a colon? write 'src: {type: sine}'"]),
    ('blocksim: 1\ntitle: "a motor\nblocks:\n  src: {type: sine}\n', "d.yaml:2:",
     ["a quote opened here (column 8) is never closed"]),
    ("blocksim: 1\nblocks:\n  src: {type: 'sine}\n  g: {type: gain}\n", "d.yaml:3:",
     ["a quote opened here (column 15) is never closed"]),
])
def test_yaml_syntax_errors_give_line_column_and_the_usual_fix(text, where, says):
    with pytest.raises(DiagramError) as exc:
        blocksim.loads(text, path="d.yaml")
    (p,) = [str(p) for p in exc.value.problems]
    assert p.startswith(where + " ")
    for s in says:
        assert s in p


def test_a_reversed_link_is_suggested_the_right_way_round():
    probs = problems("""
        blocksim: 1
        blocks:
          src: {type: sine}
          g: {type: gain}
        links:
          - g.u -> src.y
        """)
    assert len(probs) == 2                 # (g.u is not also "not connected")
    assert all(p.startswith("d.yaml:7: block ") for p in probs)
    assert "'u' is an input of it: a link written reversed?" in probs[0]
    assert "'y' is an output of it: a link written reversed?" in probs[1]
    assert all("write 'src.y -> g.u'" in p for p in probs)
