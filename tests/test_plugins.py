"""User Python blocks: ``plugins:`` files, ``type: file.py:Class`` / ``module:Class``, entry
points, and every way a user class can be wrong, each reported with the file and the block."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.compile import palette as palette_mod
from blocksim.engine.errors import DiagramError, SimulationError

ROOT = Path(__file__).resolve().parents[1]
PLUGIN = ROOT / "examples" / "plugins" / "my_friction.py"

HEADER = """
    import numpy as np
    from blocksim.engine.block import Block, Param
    """

GOOD = HEADER + """
    class Twice(Block):
        \"\"\"y = 2 u.\"\"\"
        type_name = "twice_test"
        parameters = (Param("k", "float", 2.0, "the factor"),)

        def setup(self, p):
            self.add_input("u")
            self.add_output("y", size="u")

        @staticmethod
        def outputs(t, x, z, u, p, y):
            for i in range(y.y.size):
                y.y[i] = p.k * u.u[i]
    """


def write(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.write_text(textwrap.dedent(text).lstrip())
    return p


def diagram(folder, plugins="", btype="twice_test", extra=""):
    return write(folder, "d.yaml", f"""
        blocksim: 1
        {plugins}
        blocks:
          c: {{type: constant, value: 1.5}}
          b: {{type: {btype}{extra}}}
        links: [c.y -> b.u]
        record: {{signals: {{y: b.y}}}}
        """)


def one_problem(path):
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(str(path))
    assert len(exc.value.problems) == 1, exc.value
    return exc.value.problems[0]


def test_plugins_list_and_file_class_forms(tmp_path):
    write(tmp_path, "mine.py", GOOD)
    d = diagram(tmp_path, "plugins: [mine.py]")
    assert blocksim.run(str(d), final_time=1)["y"][-1] == 3.0
    d = diagram(tmp_path, "", "mine.py:Twice", ", k: 4")
    assert blocksim.run(str(d), final_time=1)["y"][-1] == 6.0


def test_module_class_form(tmp_path, monkeypatch):
    write(tmp_path, "mymod_blocks.py", GOOD)
    monkeypatch.syspath_prepend(str(tmp_path))
    d = diagram(tmp_path, "", "mymod_blocks:Twice")
    assert blocksim.run(str(d), final_time=1)["y"][-1] == 3.0
    p = one_problem(diagram(tmp_path, "", "mymod_blocks:Thrice"))
    assert "has no class 'Thrice'" in p.message and p.where.block == "b"
    p = one_problem(diagram(tmp_path, "", "no_such_module_xyz:Twice"))
    assert "module 'no_such_module_xyz' failed to import: ModuleNotFoundError" in p.message


def test_blocks_command_lists_a_diagrams_plugins(tmp_path, capsys):
    write(tmp_path, "mine.py", GOOD)
    d = diagram(tmp_path, "plugins: [mine.py]")
    assert cli.main(["blocks", "--diagram", str(d)]) == 0
    out, _ = capsys.readouterr()
    assert "twice_test" in out
    assert cli.main(["blocks", "twice_test", "--diagram", str(d)]) == 0
    out, _ = capsys.readouterr()
    assert "y = 2 u." in out and "k (float; default 2" in out


def test_import_error_names_the_file_and_line(tmp_path):
    write(tmp_path, "broken.py", HEADER + """
    import not_a_real_module_qq
    """)
    p = one_problem(diagram(tmp_path, "plugins: [broken.py]"))
    assert p.where.file.endswith("d.yaml") and p.where.line == 2
    assert f"plugin file {tmp_path / 'broken.py'}:4 failed to import: " \
           "ModuleNotFoundError" in p.message


def test_syntax_error_names_the_file_and_line(tmp_path):
    write(tmp_path, "syntax.py", "x = 1\ndef f(:\n    pass\n")
    p = one_problem(diagram(tmp_path, "", "syntax.py:Twice"))
    assert f"{tmp_path / 'syntax.py'}:2 failed to import: SyntaxError" in p.message
    assert p.where.line == 5 and p.where.block == "b"


def test_missing_plugin_file(tmp_path):
    p = one_problem(diagram(tmp_path, "plugins: [nothere.py]"))
    assert "plugin file" in p.message and "nothere.py cannot be read" in p.message


def test_class_without_type_name(tmp_path):
    write(tmp_path, "anon.py", GOOD.replace('type_name = "twice_test"', ""))
    p = one_problem(diagram(tmp_path, "plugins: [anon.py]"))
    assert "defines no block type; Twice has no type_name" in p.message
    assert str(tmp_path / "anon.py") in p.message or "anon.py" in p.message
    p = one_problem(diagram(tmp_path, "", "anon.py:Twice"))
    assert "class Twice has no type_name" in p.message


def test_class_that_is_not_a_block(tmp_path):
    write(tmp_path, "notblock.py", "class Twice:\n    type_name = 'twice_test'\n")
    p = one_problem(diagram(tmp_path, "", "notblock.py:Twice"))
    assert "is not a block class (a subclass of engine.block.Block)" in p.message


def test_type_name_already_taken(tmp_path):
    write(tmp_path, "clash.py", GOOD.replace('"twice_test"', '"gain"'))
    p = one_problem(diagram(tmp_path, "plugins: [clash.py]", "gain", ", gain: 2"))
    assert "declares type_name 'gain', which is already the type of blocksim.blocks.math_ops.Gain" \
        in p.message


def test_setup_raising_is_a_diagram_error(tmp_path):
    write(tmp_path, "bad_setup.py", GOOD.replace('self.add_input("u")',
                                                 'self.add_input("u"); 1 / 0'))
    p = one_problem(diagram(tmp_path, "plugins: [bad_setup.py]"))
    assert p.where.block == "b"
    assert "twice_test: setup() raised ZeroDivisionError" in p.message
    assert "bad_setup.py" in p.message


def test_state_without_derivatives_is_caught_at_compile_time(tmp_path):
    write(tmp_path, "nostate.py", GOOD.replace(
        "    @staticmethod", "    def initial_continuous_state(self, p):\n"
                            "            return np.zeros(2)\n\n        @staticmethod"))
    p = one_problem(diagram(tmp_path, "plugins: [nostate.py]"))
    assert "has a continuous state of size 2 but does not define derivatives" in p.message


@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
@pytest.mark.parametrize("body, expected", [
    ("y.y[:] = np.zeros(3)", "ValueError"),                  # a wrong shape
])
@pytest.mark.slow
def test_a_wrong_write_names_the_block_file_and_line(tmp_path, body, expected, engine):
    text = GOOD.replace("y.y[i] = p.k * u.u[i]", "y.y[i] = p.k * u.u[i]\n            " + body)
    f = write(tmp_path, "wrong.py", text)
    line = f.read_text().splitlines().index("        " + body) + 1
    with pytest.warns(UserWarning) if engine == "compiled" else _nothing():
        with pytest.raises(SimulationError) as exc:
            blocksim.run(str(diagram(tmp_path, "plugins: [wrong.py]")), final_time=1,
                         engine=engine)
    assert exc.value.block == "b" and exc.value.time == 0.0
    assert expected in str(exc.value) and f"wrong.py:{line}" in str(exc.value)


@pytest.mark.parametrize("body, expected", [
    ("y.y[1] = 1.0", "IndexError"),                          # past the port
    ("y.y[0] = p.nothing", "AttributeError"),                # not a parameter
])
def test_a_wrong_write_found_at_the_start_is_refused_before_the_run(tmp_path, body,
                                                                   expected):
    """What a plugin's functions do wrong whatever their inputs (engine/compile/checks.py)
    is found before anything runs, on either engine: the compile step calls them once."""
    text = GOOD.replace("y.y[i] = p.k * u.u[i]", "y.y[i] = p.k * u.u[i]\n            " + body)
    f = write(tmp_path, "wrong.py", text)
    line = f.read_text().splitlines().index("        " + body) + 1
    p = one_problem(diagram(tmp_path, "plugins: [wrong.py]"))
    assert p.where.block == "b" and expected in p.message, p
    assert f"wrong.py:{line}" in p.message


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def test_a_write_past_the_state_names_the_block(tmp_path):
    write(tmp_path, "deriv.py", GOOD.replace(
        "    @staticmethod", "    def initial_continuous_state(self, p):\n"
                            "            return np.zeros(2)\n\n"
                            "        @staticmethod\n"
                            "        def derivatives(t, x, z, u, p, dx):\n"
                            "            for i in range(3):\n"
                            "                dx[i] = 0.0\n\n        @staticmethod", 1))
    p = one_problem(diagram(tmp_path, "plugins: [deriv.py]"))
    assert p.where.block == "b"
    assert "derivatives() reads or writes past" in p.message and "deriv.py:" in p.message
    assert "IndexError" in p.message and "x: 2 (initial_continuous_state)" in p.message


def test_an_update_past_the_discrete_state_names_the_block(tmp_path):
    write(tmp_path, "upd.py", GOOD.replace(
        "    @staticmethod", "    def initial_discrete_state(self, p):\n"
                            "            return np.zeros(1)\n\n"
                            "        @staticmethod\n"
                            "        def update(t, x, z, u, p, fired):\n"
                            "            z[3] = 1.0\n\n        @staticmethod", 1).replace(
        'self.add_input("u")', 'self.add_input("u"); self.add_event_input("in")'))
    d = write(tmp_path, "d.yaml", """
        blocksim: 1
        plugins: [upd.py]
        blocks:
          c: {type: constant, value: 1.5}
          clk: {type: clock, period: 0.1}
          b: {type: twice_test}
        links: [c.y -> b.u]
        events: [clk -> b]
        """)
    p = one_problem(d)
    assert p.where.block == "b"
    assert "update() reads or writes past" in p.message and "upd.py:" in p.message
    assert "z: 1 (initial_discrete_state)" in p.message


def test_user_plugin_file_from_examples(tmp_path, monkeypatch):
    monkeypatch.setenv("BLOCKSIM_TRUST_CODE", "1")   # (the plugin is outside the diagram folder)
    d = write(tmp_path, "d.yaml", f"""
        blocksim: 1
        plugins: [{PLUGIN}]
        blocks:
          w: {{type: sine, amplitude: 10, frequency: 1, phase: 0.3}}
          f: {{type: my_coulomb_viscous, Fc: 2, Fv: 3, nu: 1, S: 1}}
        links: [w.y -> f.qd]
        solver: {{final_time: 4}}
        record: {{signals: {{F: f.F, v: w.y}}}}
        """)
    r = blocksim.run(str(d))
    assert r.stats.zero_crossings == 1
    away = np.abs(r["v"]) > 1e-6       # at the crossing itself the mode is already switched
    assert away.sum() >= len(r.t) - 1
    np.testing.assert_allclose(r["F"][away], -(2 * np.sign(r["v"][away]) + 3 * r["v"][away]),
                               atol=1e-9)


# ---- entry points --------------------------------------------------------------------------
class _FakeEP:
    def __init__(self, name, value, fn):
        self.name, self.value, self._fn = name, value, fn

    def load(self):
        return self._fn()


def test_broken_entry_point_is_reported_not_fatal(tmp_path, monkeypatch):
    from blocksim.engine.block.api import Block

    class Fine(Block):
        type_name = "ep_fine"

        def setup(self, p):
            self.add_output("y", size=1)

        def outputs(self, t, x, z, u, p):
            return (np.ones(1),)

    def broken():
        raise ImportError("No module named 'scipy_extra'")

    def real():
        from blocksim import blocks
        return blocks.palette

    eps = [_FakeEP("builtin", "blocksim.blocks:palette", real),
           _FakeEP("good", "goodpkg:blocks", lambda: lambda: [Fine]),
           _FakeEP("bad", "badpkg.blocks:palette", broken)]
    monkeypatch.setattr(palette_mod.metadata, "entry_points", lambda group: eps)
    monkeypatch.setattr(palette_mod, "_DEFAULT", None)
    reg = palette_mod.default_registry()
    assert "ep_fine" in reg and "gain" in reg
    assert len(reg.load_errors) == 1
    assert "entry point 'bad' (badpkg.blocks:palette) of group blocksim.blocks failed to " \
           "load: ImportError" in reg.load_errors[0]
    d = write(tmp_path, "d.yaml", """
        blocksim: 1
        blocks: {x: {type: badpkg_block}}
        """)
    p = one_problem(d)
    assert "unknown block type 'badpkg_block'" in p.message
    assert "note: entry point 'bad'" in p.message
