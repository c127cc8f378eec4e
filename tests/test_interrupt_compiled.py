"""Ctrl-C and SIGTERM stop a compiled run promptly and keep what it computed (issue 12).

The compiled loop returns to Python after 20,000 events and also after a budget of work that
the driver keeps at 20-100 ms a call (docs/solvers.md), so a run without events (or one
creeping through zero crossings) stops on Ctrl-C as promptly as any other. The
bound asserted below (5 s from the signal to the exit, results written) is generous against
the measured figure (printed; ~0.1-0.3 s), and far below the run's own length (1e8 s of
simulated time, about 26 minutes).
"""
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from longrun import VDP, default_sigint  # (tests/longrun.py)

import blocksim


@pytest.mark.parametrize("signame, code", [("SIGINT", 130), ("SIGTERM", 143)])
@pytest.mark.slow
def test_a_compiled_run_without_events_stops_at_once(tmp_path, signame, code):
    # the structure compiled (and cached on disk) here, so the child only loads it
    r = blocksim.run(blocksim.loads(VDP.replace("FINAL", "20"), path="v.yaml"), engine="compiled")
    assert r.ok and r.solver["engine"] == "compiled"
    path = tmp_path / "vdp.yaml"
    # (1e8 s: about 26 minutes uninterrupted; 1e6 s ran whole in 15.5 s, less than the
    # retries' waits on a loaded machine, which then saw the run end with 0 before the signal)
    path.write_text(VDP.replace("FINAL", "1e8"))
    # well into the kernel: a signal that lands while the structure's code still loads, or
    # early in the run (a busy machine: the suite runs on two workers), leaves nothing or
    # little written, and a child is started again, into a new folder, with twice the wait
    for attempt, wait in enumerate((3.0, 6.0, 12.0)):
        out = tmp_path / f"o{attempt}"
        p = subprocess.Popen([sys.executable, "-m", "blocksim.cli", "run", str(path),
                              "--engine", "compiled", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=default_sigint)
        deadline = time.monotonic() + 120
        while not (out / ".blocksim.lock").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(wait)
        try:
            assert p.poll() is None
            t0 = time.monotonic()
            os.kill(p.pid, getattr(signal, signame))
            _, err = p.communicate(timeout=120)
        finally:                    # (a child that outlived a failed assert: not left running)
            if p.poll() is None:
                p.kill()
                p.communicate()
        took = time.monotonic() - t0
        if (out / "run.json").exists() and (out / "signals.csv").exists() and \
                (out / "signals.csv").read_text().count("\n") > 10 and \
                (json.loads((out / "run.json").read_text()).get("t_end") or 0) > 100:
            break
    print(f"{signame}: exit {took:.3f} s after the signal")
    assert p.returncode == code, err
    assert took < 5.0
    assert "interrupted at t = " in err and "Traceback" not in err
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted" and 100 < info["t_end"] < 1e8
    assert (out / "signals.csv").read_text().count("\n") > 10   # what it computed is kept
