# The DC motor speed loop (diagrams/examples/dc_motor_speed_pi.yaml) for five proportional
# gains over two decades, Ti fixed: the step-response metrics of the 300 rad/s set point
# (before the load step at 0.5 s) and the dip the load step causes.
#
# Run:   blocksim sweep diagrams/studies/motor_speed_kp.yaml --workers 1
#        blocksim plot-sweep runs/motor_speed_kp --metric overshoot
study: 1
title: DC motor speed loop, 1 ms discrete PI, ±12 V, against Kp
diagram: ../examples/dc_motor_speed_pi.yaml
grid:
  Kp: 0.01:1:5:log          # [V s/rad] 0.01, 0.0316, 0.1, 0.316, 1
metrics:
  overshoot: overshoot(before(0.5, w), w_ref)              # [%]
  rise_time: rise_time(before(0.5, w), w_ref)              # [s]  10-90 %
  settling_time: settling_time(before(0.5, w), w_ref)      # [s]  2 %
  ess: steady_state_error(before(0.5, w), w_ref)           # [rad/s] at 0.5 s
  load_dip: w_ref - min(after(0.5, w))                     # [rad/s]
out: runs/motor_speed_kp
