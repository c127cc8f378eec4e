# The speed loop of a small DC motor: a discrete PI controller sampled every 1 ms, its output
# limited to ±12 V with clamping anti-windup, a 300 rad/s set point from t = 0 and a load
# torque step of 0.02 N·m at t = 0.5 s.
#
#   L di/dt = V - R i - K w,   J dw/dt = K i - b w - T_load        (dc_motor_plain)
#   V_k = sat(Kp e_k + I_k),   I_(k+1) = I_k + Ts Ki e_k,  e_k = w_ref - w(k Ts)
#   (forward Euler; the integration stops while V is at a limit and e pushes it further)
#
# Run:    blocksim run diagrams/examples/dc_motor_speed_pi.yaml --plot
# Sweep:  blocksim sweep diagrams/studies/motor_speed_kp.yaml      (five Kp, the step metrics)
# Draw:   blocksim draw diagrams/examples/dc_motor_speed_pi.yaml
blocksim: 1
title: DC motor speed loop, 1 ms discrete PI, ±12 V
context:
  Ts: 1e-3            # [s]      controller period
  w_ref: 300          # [rad/s]  set point
  Kp: 0.05            # [V s/rad]
  Ti: 0.02            # [s]      integral time (Ki = Kp / Ti)
  V_max: 12           # [V]      supply
  T_load: 0.02        # [N m]    load torque from t = 0.5 s
  final_time: 1
blocks:
  ref:   {type: step, time: 0, after: w_ref}
  err:   {type: sum, signs: "+-"}
  clk:   {type: clock, period: Ts}
  pi:    {type: discrete_pid, Kp: Kp, Ki: Kp/Ti, Kd: 0, Ts: Ts, lower: -V_max, upper: V_max,
          anti_windup: clamping}
  motor: {type: dc_motor_plain, load: true}
  load:  {type: step, time: 0.5, after: T_load}
links:
  - ref.y -> err.u1
  - motor.w -> err.u2
  - err.y -> pi.e
  - pi.u -> motor.V
  - load.y -> motor.T_load
events:
  - clk -> pi
solver: {final_time: final_time, rtol: 1e-8, atol: 1e-8}
record:
  on: clk
  signals: {w: motor.w, V: pi.u, i: motor.i, r: ref.y}
figures:
  speed:
    title: DC motor speed loop, 1 ms discrete PI, ±12 V
    panels:
      - {ylabel: "w [rad/s]", lines: {speed: w, set point: r}}
      - {ylabel: "V [V]", lines: {V: V}}
      - {ylabel: "i [A]", lines: {i: i}}
