# A diagram that does not compile, on purpose: its PI (a discrete state space with D != 0,
# direct feedthrough) closes an algebraic loop. `blocksim draw` draws it with the loop in red
# (docs/drawing.md); `blocksim validate` names the cycle.
blocksim: 1
title: A PI speed loop closed through a direct-feedthrough state space
context: {Ts: 0.01}
blocks:
  ref:  {type: step, time: 0, after: 1}
  err:  {type: sum, signs: "+-"}
  clk:  {type: clock, period: Ts}
  pi:   {type: discrete_state_space, A: [[1]], B: [[0.01]], C: [[1]], D: 2}
  sat:  {type: saturation, upper: 12, lower: -12}
  plant: {type: transfer_function, num: [1], den: [0.1, 1]}
  gain: {type: gain, gain: 1}
links:
  - ref.y -> err.u1
  - err.y -> pi.u
  - pi.y -> sat.u
  - sat.y -> gain.u
  - gain.y -> err.u2
  - sat.y -> plant.u
events:
  - clk -> pi
record: {signals: {y: plant.y}}
