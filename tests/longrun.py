"""What the Ctrl-C tests share (tests/test_interrupt_compiled.py, tests/test_aot.py): a long
compiled run without events, and a child process's SIGINT as a terminal gives it."""
import signal

# Van der Pol, mu = 1, no clock, no event: 1e6 s of RK45 at rtol 1e-9 (FINAL: the final time)
VDP = """
blocksim: 1
blocks:
  x1: {type: integrator, initial: 2}
  x2: {type: integrator, initial: 0}
  f:  {type: expression, inputs: 2, expr: "(1 - u1**2)*u2 - u1"}
links: [x2.y -> x1.u, x1.y -> f.u1, x2.y -> f.u2, f.y -> x2.u]
solver: {method: RK45, rtol: 1e-9, atol: 1e-12, final_time: FINAL}
record: {every: 10, signals: {x1: x1.y}}
"""


def default_sigint():
    """(in the child, before exec) SIGINT at its default, as in a terminal: a child of a
    process started from a background shell inherits it ignored, and Python then installs
    no KeyboardInterrupt handler (tests/test_cli.py does the same)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
