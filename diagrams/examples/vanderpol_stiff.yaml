# Van der Pol's oscillator with mu = 1000: relaxation oscillations, stiff on the slow parts
# of the cycle (Hairer & Wanner, "Solving ODEs II", §IV.1), period about (3 - 2 ln 2) mu.
#
#   x1' = x2,   x2' = mu (1 - x1^2) x2 - x1,    x(0) = (2, 0)
#
# The default method (auto): Dormand-Prince 5(4) while it may, Radau IIA where it must.
# Run:  blocksim run diagrams/examples/vanderpol_stiff.yaml --plot
blocksim: 1
title: Van der Pol oscillator, mu = 1000
context:
  mu: 1000
  final_time: 3000
blocks:
  x1: {type: integrator, initial: 2}
  x2: {type: integrator, initial: 0}
  f:  {type: expression, inputs: 2, expr: "mu*(1 - u1**2)*u2 - u1"}
links:
  - x2.y -> x1.u
  - x1.y -> f.u1
  - x2.y -> f.u2
  - f.y -> x2.u
solver: {final_time: final_time, rtol: 1e-6, atol: 1e-6}
record:
  signals: {x1: x1.y, x2: x2.y}
figures:
  vdp:
    title: Van der Pol, mu = 1000
    panels:
      - {ylabel: "x1", lines: {x1: x1}}
