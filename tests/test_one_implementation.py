"""A block is written once: a user's plugin (outside the palette, with a continuous state and a
zero crossing) runs compiled and interpreted from the same functions and gets the same run; a
write past its port is an error naming the block, its file and line, on either engine."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import blocksim

PLUGIN = '''
import math
from blocksim.engine.block import Block, Param


class Relay(Block):
    """A first-order lag driven towards +1 or -1 by a relay with hysteresis.

    dx/dt = (s - x) / tau with s = +1 after x falls below -h, -1 after x rises above +h
    (the mode z[0] holds s; two surfaces: x - h and x + h). y = x, m = s.
    """

    type_name = "relay_lag"
    parameters = (Param("tau", "float", 0.1, min=0, strict=True),
                  Param("h", "float", 0.5, min=0, strict=True))

    def setup(self, p):
        self.add_output("y", size=1, depends_on=())
        self.add_output("m", size=1, depends_on=())

    def initial_continuous_state(self, p):
        import numpy as np
        return np.zeros(1)

    def initial_discrete_state(self, p):
        import numpy as np
        return np.ones(1)

    @property
    def n_zero_crossings(self):
        return 2

    @staticmethod
    def outputs(t, x, z, u, p, y):
        y.y[0] = x[0]
        y.m[0] = z[0]
        WRITE_PAST

    @staticmethod
    def derivatives(t, x, z, u, p, dx):
        dx[0] = (z[0] - x[0]) / p.tau

    @staticmethod
    def zero_crossings(t, x, z, u, p, g):
        g[0] = x[0] - p.h
        g[1] = x[0] + p.h

    @staticmethod
    def select_modes(t, x, z, u, p, crossed, fresh):
        if fresh:
            return
        if crossed[0] > 0:
            z[0] = -1.0
        elif crossed[1] < 0:
            z[0] = 1.0
'''

DIAGRAM = '''
blocksim: 1
plugins: [relay.py]
blocks:
  r: {type: relay_lag, tau: 0.1, h: 0.5}
solver: {method: METHOD, final_time: 2.0, step: 1e-3, max_step: 1e-3}
record: {signals: [r.y, r.m], every: 0.01}
'''


def _write(tmp_path, write_past="pass", method="RK4"):
    (tmp_path / "relay.py").write_text(PLUGIN.replace("WRITE_PAST", write_past))
    p = tmp_path / "d.yaml"
    p.write_text(DIAGRAM.replace("METHOD", method))
    return str(p)


def _exact_switch_times(tau, h, t_end):
    """The relay's switching instants, in closed form: from x = a towards s the lag reaches
    b after tau * ln((s - a) / (s - b))."""
    times, t, x, s = [], 0.0, 0.0, 1.0
    while True:
        target = h if s > 0 else -h
        t += tau * np.log((s - x) / (s - target))
        if t > t_end:
            return times
        times.append(t)
        x, s = target, -s


@pytest.mark.parametrize("method", ["RK4", "RK45"])
@pytest.mark.slow
def test_a_plugin_written_once_runs_compiled_and_as_python_with_the_same_answer(tmp_path,
                                                                                 method):
    path = _write(tmp_path, method=method)
    notices = []
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        rc = blocksim.run(path, engine="compiled")
        notices = [str(x.message) for x in w]
    ri = blocksim.run(path, engine="interpreted")
    assert rc.solver["engine"] == "compiled", notices
    assert ri.solver["engine"] == "interpreted"
    if method == "RK4":      # fixed step: the same steps, the same samples
        assert rc.stats.zero_crossings == ri.stats.zero_crossings >= 30
        np.testing.assert_allclose(rc["r.y"], ri["r.y"], rtol=0, atol=1e-9)
        np.testing.assert_array_equal(rc["r.m"], ri["r.m"])
    else:                    # RK45: the compiled loop's own Dormand-Prince against scipy's
        np.testing.assert_allclose(rc["r.y"], ri["r.y"], rtol=0, atol=1e-5)
    # and both are right: the mode switches where the closed form says
    exact = _exact_switch_times(0.1, 0.5, 2.0)
    for r in (rc, ri):
        m = r["r.m"]
        jumps = r.t[1:][np.diff(m) != 0]
        assert len(jumps) == len(exact)
        assert np.all(np.abs(jumps - np.array(exact)) <= 0.01 + 1e-9)   # the record grid


#: a write past a port once the run is under way (at the start, the compile step's first
#: call of the function finds it before the run: engine/compile/checks.py)
LATE_WRITE = "if t > 0.05:\n            y.m[1] = 999.0"


@pytest.mark.parametrize("engine", ["compiled", "interpreted"])
def test_a_write_past_a_port_stops_the_run_naming_the_block_file_and_line(tmp_path, engine):
    path = _write(tmp_path, write_past=LATE_WRITE)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = blocksim.run(path, engine=engine, check=False)
    assert r.status == "failed" and 0.05 < r.error.time < 0.051
    msg = str(r.error)
    assert "'r'" in msg or " r:" in msg or "block r" in msg, msg
    assert "IndexError" in msg and "relay.py:" in msg, msg
    line = PLUGIN.replace("WRITE_PAST", LATE_WRITE).splitlines().index(
        "            y.m[1] = 999.0") + 1
    assert f"relay.py:{line}" in msg, msg


def test_an_old_style_callback_is_refused_before_anything_runs(tmp_path):
    src = PLUGIN.replace("    @staticmethod\n    def outputs(t, x, z, u, p, y):",
                         "    def outputs(self, t, x, z, u, p):").replace("WRITE_PAST", "pass")
    (tmp_path / "relay.py").write_text(src)
    (tmp_path / "d.yaml").write_text(DIAGRAM.replace("METHOD", "RK4"))
    with pytest.raises(blocksim.DiagramError) as e:
        blocksim.load(str(tmp_path / "d.yaml")) and blocksim.compile(str(tmp_path / "d.yaml"))
    assert "outputs() must be a @staticmethod outputs(t, x, z, u, p, y)" in str(e.value)


def test_the_python_run_shows_the_traceback_into_the_blocks_code(tmp_path, capsys):
    from blocksim import cli
    path = _write(tmp_path, write_past=LATE_WRITE)
    code = cli.main(["run", path, "--engine", "interpreted", "--traceback",
                     "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith("error: ") and "block 'r'" in err
    assert "Traceback (most recent call last)" in err
    assert "relay.py" in err and "y.m[1] = 999.0" in err and "IndexError" in err
