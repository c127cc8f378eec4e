# A DC motor with a fast electrical pole (L/R = 1e-6 s) under a digital PD position
# controller sampled every 1e-4 s: the continuous part is stiff (the coil's pole is 100 times
# faster than the controller's clock, the mechanics 10^5 times slower).
#
#   q'' = (Q_e - b q') / Theta,   L Q_e' = -R Q_e - K^2 q' + K U     (no load arm: m = 0)
#   U   = Kp (q_ref - q[k]) - Kd q'[k]     held between ticks (sample-and-hold)
#
# The default method (auto) switches from Dormand-Prince 5(4) to Radau IIA on the stiff coil.
# Run:  blocksim run diagrams/examples/dc_motor_fast_pole.yaml --plot
blocksim: 1
title: DC motor with a fast electrical pole under a 1e-4 s digital PD controller
context:
  L: 1e-6             # [H]   (R = 1 Ohm: L/R = 1e-6 s)
  R: 1
  dt: 1e-4            # [s]   controller period
  q_ref: 1.0          # [rad] set point
  Kp: 2000            # [V/rad]
  Kd: 200             # [V s/rad]
  final_time: 2
blocks:
  motor: {type: dc_motor, L: L, R: R, m: 0}
  zero:  {type: constant, value: 0}
  clk:   {type: clock, period: dt}
  q_k:   {type: samphold}
  qd_k:  {type: samphold}
  pd:    {type: expression, inputs: 2, expr: "Kp*(q_ref - u1) - Kd*u2"}
  U:     {type: samphold}
links:
  - motor.q -> q_k.u
  - motor.qd -> qd_k.u
  - q_k.y -> pd.u1
  - qd_k.y -> pd.u2
  - pd.y -> U.u
  - U.y -> motor.U
  - zero.y -> motor.Q_ext
events:
  - clk -> q_k
  - clk -> qd_k
  - clk -> U
solver: {final_time: final_time, rtol: 1e-8, atol: 1e-10}
record:
  every: 1e-3
  signals: {q: motor.q, qd: motor.qd, Qe: motor.Qe, U: U.y}
figures:
  motor:
    title: DC motor, fast electrical pole, digital PD
    panels:
      - {ylabel: "q [rad]", lines: {q: q}}
      - {ylabel: "Q_e [N m]", lines: {Q_e: Qe}}
