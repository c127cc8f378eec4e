# Robertson's chemical kinetics (Robertson 1966; Hairer & Wanner, "Solving ODEs II", §IV.1):
# three species, rate constants spanning nine orders of magnitude -- the classic stiff test.
#
#   y1' = -0.04 y1 + 1e4 y2 y3
#   y2' =  0.04 y1 - 1e4 y2 y3 - 3e7 y2^2
#   y3' =                        3e7 y2^2          y(0) = (1, 0, 0),  y1 + y2 + y3 = 1
#
# No solver method is named: the default, auto (blocksim's automatic method), starts
# explicit (Dormand-Prince 5(4)), detects the stiffness and switches to Radau IIA. Try
# --solver Radau or BDF; an explicit method (RK45) takes millions of steps here.
# Run:  blocksim run diagrams/examples/robertson.yaml --plot
blocksim: 1
title: Robertson's stiff chemical kinetics
context:
  k1: 0.04
  k2: 3e7
  k3: 1e4
  final_time: 1e5
blocks:
  y1: {type: integrator, initial: 1}
  y2: {type: integrator, initial: 0}
  y3: {type: integrator, initial: 0}
  d1: {type: expression, inputs: 3, expr: "-k1*u1 + k3*u2*u3"}
  d2: {type: expression, inputs: 3, expr: "k1*u1 - k3*u2*u3 - k2*u2**2"}
  d3: {type: expression, inputs: 1, expr: "k2*u1**2"}
links:
  - y1.y -> d1.u1
  - y2.y -> d1.u2
  - y3.y -> d1.u3
  - y1.y -> d2.u1
  - y2.y -> d2.u2
  - y3.y -> d2.u3
  - y2.y -> d3.u1
  - d1.y -> y1.u
  - d2.y -> y2.u
  - d3.y -> y3.u
solver: {final_time: final_time, rtol: 1e-6, atol: 1e-10}
record:
  signals: {y1: y1.y, y2: y2.y, y3: y3.y}
figures:
  kinetics:
    title: Robertson's kinetics
    panels:
      - {ylabel: "concentration", lines: {y1: y1, y3: y3}}
      - {ylabel: "y2", lines: {y2: y2}}
