"""The README says what is: its diagram is the shipped example's loop and runs, the commands it
shows exist, the files it names are there."""
import re
from pathlib import Path

import pytest

import blocksim
from blocksim.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(text, lang):
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_the_readme_diagram_is_the_shipped_speed_loop_and_runs():
    (yaml_text,) = _blocks(README, "yaml")
    d = blocksim.loads(yaml_text, path=str(ROOT / "speed.yaml"))
    ex = blocksim.load(ROOT / "diagrams/examples/dc_motor_speed_pi.yaml")
    assert [(b.name, b.type) for b in d.blocks] == [(b.name, b.type) for b in ex.blocks]
    for b, e in zip(d.blocks, ex.blocks):
        assert {k: v for k, v in b.params.items()} == \
            {k: v for k, v in e.params.items() if k in b.params}, b.name
        assert set(e.params) - set(b.params) <= {"Kd"}     # the example spells Kd: 0 out
    key = lambda links: [(l.src.block, l.src.port, [(p.block, p.port) for p in l.dsts])
                         for l in links]
    assert key(d.links) == key(ex.links) and key(d.events) == key(ex.events)
    assert {k: v for k, v in d.context.items()} == \
        {k: v for k, v in ex.context.items() if k != "final_time"}
    r = blocksim.run(d, final_time=0.02, engine="interpreted")
    assert r.status == "ok"
    w = r["w"]
    # 20 ticks at the 12 V limit from rest: the speed rises, and no faster than the motor can
    assert 0 < w[-1] < 300 and (w[1:] >= w[:-1]).all()


def _commands(text):
    lines = "\n".join(_blocks(text, "bash")).splitlines()
    return [ln.split()[1] for ln in lines if ln.startswith("blocksim ")]


def test_every_command_the_readme_shows_is_one_the_cli_has():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    shown = set(_commands(README))
    assert {"run", "sweep", "serve", "linearize", "import", "export"} <= shown
    assert shown <= set(sub.choices), shown - set(sub.choices)


@pytest.mark.parametrize("path", sorted(set(re.findall(
    r"((?:docs|diagrams|benchmarks|engine|blocks|tests)/[\w./-]+\.(?:md|yaml|py|png))", README))))
def test_every_file_the_readme_names_is_there(path):
    assert (ROOT / path).exists(), path


def test_the_cli_modules_docstring_names_every_command():
    import blocksim.cli as cli
    sub = next(a for a in build_parser()._actions
               if a.__class__.__name__ == "_SubParsersAction")
    listed = cli.__doc__.split("engine's modules:")[1].split(".")[0]
    assert sorted(c.strip() for c in listed.replace("\n", " ").split(",")) == sorted(sub.choices)
