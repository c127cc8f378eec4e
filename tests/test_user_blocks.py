"""A user's block, written as docs/compose-a-block.md says, with the mistakes a newcomer makes:
each one is an error naming the block (and its file and line), on both engines, before the run
when it can be found there, during it otherwise; numba's refusals name the block under
``--engine compiled`` (exit 2) and ``auto`` says it runs interpreted; a plain module-level
helper runs compiled as it runs in Python."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim import cli
from blocksim.engine.errors import DiagramError

#: an elasto-plastic bristle (engine/block/api.py's contract), its mistakes chosen at run
#: time by the float parameter ``mistake`` (data of the run: one compiled structure for all),
#: each made once the run is past ``after`` (at the start the compile step would find it)
BRISTLE = '''
import math

import numpy as np

from blocksim.engine.block import Block, Param


def sat(v, lim):
    """A plain module-level helper that both compute functions call."""
    return max(-lim, min(lim, v))


class Bristle(Block):
    type_name = "bristle_test"
    parameters = (Param("k", "float", 100.0), Param("Fc", "float", 1.0),
                  Param("mistake", "float", 0.0), Param("after", "float", 0.05))

    def setup(self, p):
        self.add_input("v", size=1)
        self.add_output("F", size=1)

    def initial_continuous_state(self, p):
        return np.zeros(1)

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.F[0] = -sat(p.k * x[0], p.Fc)
        if t > p.after:
            if p.mistake == 1.0:
                y.F[1] = 1.0                          # MISTAKE 1: past the port
            elif p.mistake == 2.0:
                y.F[:] = np.zeros(2)                  # MISTAKE 2: a wrong shape
            elif p.mistake == 3.0:
                raise ValueError("the bristle broke")  # MISTAKE 3: an exception

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = u.v[0] * (1.0 - sat(p.k * x[0], p.Fc) / p.Fc * math.copysign(1.0, u.v[0]))
        if t > p.after and p.mistake == 4.0:
            dx[1] = 0.0                               # MISTAKE 4: past the state
'''

DIAGRAM = '''
blocksim: 1
plugins: [bristle.py]
blocks:
  v: {type: sine, amplitude: 0.05, frequency: 6.0}
  fr: {type: bristle_test, k: 1000, mistake: MISTAKE}
  i: {type: integrator}
links: [v.y -> fr.v, fr.F -> i.u]
solver: {method: RK4, step: 1e-3, final_time: FINAL}
record: {signals: {F: fr.F, I: i.y}}
'''


def _diagram(tmp_path: Path, mistake=0, plugin=BRISTLE, final=0.2) -> str:
    if not (tmp_path / "bristle.py").exists() or \
            (tmp_path / "bristle.py").read_text() != plugin:
        (tmp_path / "bristle.py").write_text(plugin)
    d = tmp_path / f"d{mistake}_{final}.yaml"
    d.write_text(DIAGRAM.replace("MISTAKE", str(mistake)).replace("FINAL", str(final)))
    return str(d)


@pytest.fixture(scope="module")
def shared(tmp_path_factory):
    """One folder for the runs of one plugin file: one structure, compiled once (its
    mistakes are data of the run)."""
    return tmp_path_factory.mktemp("bristle")


def _line(plugin: str, marker: str) -> int:
    return next(i for i, ln in enumerate(plugin.splitlines(), 1) if marker in ln)


def _run(path, engine, **kw):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = blocksim.run(path, engine=engine, check=False, **kw)
    return r, [str(x.message) for x in w]


@pytest.mark.slow
@pytest.mark.parametrize("mistake, what", [(1, "IndexError"), (2, "ValueError"),
                                           (3, "ValueError: the bristle broke"),
                                           (4, "IndexError")])
@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
def test_a_mistake_during_the_run_stops_it_naming_the_block_file_and_line(shared, engine,
                                                                          mistake, what):
    r, notes = _run(_diagram(shared, mistake), engine)
    assert r.status == "failed" and r.error.block == "fr", r.error
    msg = str(r.error)
    assert what in msg and f"bristle.py:{_line(BRISTLE, f'MISTAKE {mistake}')}" in msg, msg
    assert 0.05 < r.error.time <= 0.052
    assert r.t.size >= 50 and r.t[-1] <= 0.052          # (what it computed is kept)
    if engine == "compiled":      # (the compiled run stopped, and the Python run named it)
        assert r.solver["engine"] == "interpreted"
        assert len(notes) == 1 and "the compiled run stopped" in notes[0], notes


@pytest.mark.slow
def test_a_module_level_helper_runs_compiled_as_it_runs_in_python(shared):
    path = _diagram(shared, final=1.0)
    rc, notes = _run(path, "compiled")
    ri, _ = _run(path, "interpreted")
    assert rc.solver["engine"] == "compiled" and not notes, notes
    assert rc.ok and ri.ok
    assert np.max(np.abs(rc["F"])) == pytest.approx(1.0)    # (the helper saturates it)
    np.testing.assert_allclose(rc["F"], ri["F"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rc["I"], ri["I"], rtol=0, atol=1e-12)


def _fix(old: str, new: str) -> str:
    assert old in BRISTLE
    return BRISTLE.replace(old, new)


@pytest.mark.parametrize("engine", ["interpreted", "compiled"])
@pytest.mark.parametrize("plugin, marker, words", [
    (_fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n",
          "        return -sat(p.k * x[0], p.Fc)  # RETURNS\n"),
     "RETURNS", ("outputs() returns a value", "write into the output ports")),
    (_fix("        return np.zeros(1)\n", "        return np.zeros(2)\n"),
     "dx[0] = u.v[0]", ("derivatives()", "leaves dx[1] unwritten",
                        "initial_continuous_state declares 2")),
    (_fix("        return np.zeros(1)\n", "        return np.zeros(0)\n"),
     "y.F[0] = -sat", ("outputs() reads or writes past", "x: 0 (initial_continuous_state)")),
    (_fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n", "        y.F[0] = -sat(p.K * x[0], p.Fc)\n"),
     "y.F[0] = -sat", ("AttributeError", "p k, Fc, mistake, after")),
], ids=["returns-a-value", "state-too-large", "state-undeclared", "no-such-parameter"])
def test_a_mistake_in_what_a_block_declares_is_refused_before_the_run(tmp_path, engine, plugin,
                                                                      marker, words):
    path = _diagram(tmp_path, plugin=plugin)
    with pytest.raises(DiagramError) as exc:
        blocksim.run(path, engine=engine)
    (p,) = exc.value.problems
    assert p.where.block == "fr" and p.where.line == _line(DIAGRAM, "  fr:"), p
    for w in words:
        assert w in p.message, p.message
    line = _line(plugin, marker)
    assert (f"bristle.py:{line}" in p.message or
            (marker == "dx[0] = u.v[0]" and "bristle.py:" in p.message)), p.message


def test_surfaces_declared_and_written_must_agree(tmp_path):
    plugin = BRISTLE.replace("    def setup(self, p):", '''    @property
    def n_zero_crossings(self):
        return 2

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = u.v[0]

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        pass

    def setup(self, p):''')
    with pytest.raises(DiagramError) as exc:
        blocksim.compile(_diagram(tmp_path, plugin=plugin))
    msg = str(exc.value)
    assert "block 'fr'" in msg and "zero_crossings()" in msg and "leaves g[1] unwritten" in msg
    assert "n_zero_crossings declares 2" in msg


#: code numba's nopython mode does not take (a % format): the interpreted engine runs it
UNCOMPILABLE = _fix("        y.F[0] = -sat(p.k * x[0], p.Fc)\n",
                    "        y.F[0] = -sat(p.k * x[0], p.Fc) + 0.0 * len('%.3f' % t)  # FMT\n")


def test_code_numba_refuses_stops_a_compiled_run_naming_the_block(tmp_path, capsys):
    path = _diagram(tmp_path, plugin=UNCOMPILABLE)
    with pytest.raises(DiagramError) as exc:
        blocksim.run(path, engine="compiled")
    (p,) = exc.value.problems
    assert p.where.block == "fr" and p.where.line == _line(DIAGRAM, "  fr:")
    line = _line(UNCOMPILABLE, "# FMT")
    assert "numba cannot compile outputs()" in p.message and f"bristle.py:{line}" in p.message
    assert "mod(" in p.message and "'%.3f' % t" in p.message    # (numba's reason, the code)
    assert "--engine interpreted" in p.message
    code = cli.main(["run", path, "--engine", "compiled", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith(f"error: {path}:{_line(DIAGRAM, '  fr:')}: block 'fr': "
                                         "numba cannot compile")
    assert err.count("\n") == 1 and "Traceback" not in err


def test_code_numba_refuses_runs_interpreted_on_auto_saying_so(tmp_path, monkeypatch, capsys):
    from blocksim.engine import simulate
    monkeypatch.setattr(simulate, "AUTO_WORK", 0)          # (auto would compile this run)
    path = _diagram(tmp_path, plugin=UNCOMPILABLE)
    code = cli.main(["run", path, "--out", str(tmp_path / "o")])
    out, err = capsys.readouterr()
    assert code == 0 and "(interpreted)" in out
    assert err.startswith("notice: ") and "block 'fr': numba cannot compile outputs()" in err
    assert "running interpreted" in err and err.count("\n") == 1
