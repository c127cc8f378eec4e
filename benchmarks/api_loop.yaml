blocksim: 1
title: DC motor speed loop with a 1 ms discrete PI and a ±12 V saturation (benchmarks/api_loop.py)
description: >
  The first diagram of issue 33's user: the PI as a discrete state space (x' = x + Ts e,
  u = Ki x + Kp e), the motor's speed per volt as a transfer function,
  K / ((J s + b)(L s + R) + K^2), a unit step of the set speed at 0.1 s, 2 s.
context:
  Kp: 0.2
  Ki: 5
  Ts: 1e-3
  R: 1
  L: 0.5
  J: 0.01
  b: 0.1
  K: 0.01
blocks:
  ref:   {type: step, time: 0.1, after: 1}
  clk:   {type: clock, period: Ts}
  err:   {type: sum, signs: +-}
  pi:    {type: discrete_state_space, A: 1, B: Ts, C: Ki, D: Kp}
  sat:   {type: saturation, upper: 12, lower: -12}
  motor: {type: transfer_function, num: [K], den: [J*L, J*R + b*L, b*R + K*K]}
links:
  - ref.y -> err.u1
  - motor.y -> err.u2
  - err.y -> pi.u
  - pi.y -> sat.u
  - sat.y -> motor.u
events:
  - clk -> pi
solver: {method: RK45, rtol: 1e-8, atol: 1e-10, final_time: 2}
record:
  on: clk
  signals: {w: motor.y, v: sat.y}
