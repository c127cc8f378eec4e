blocksim: 1
title: Xcos skeleton - sampled sine through a continuous time delay
description: >
  The case of ../shared/xcos_skeleton.sce: sine (amplitude 1, 2*pi*5 rad/s, phase 0.5)
  -> sample-and-hold on a 1e-3 s clock from t = 0 -> time delay 0.01 -> recorded on the clock.
context:
  f: 5
  T: 0.01
  dt: 1e-3
blocks:
  src:   {type: sine, amplitude: 1, frequency: 2*pi*f, phase: 0.5}
  clk:   {type: clock, period: dt, offset: 0}
  hold:  {type: samphold}
  delay: {type: time_delay, delay: T, initial: 0}
links:
  - src.y -> hold.u
  - hold.y -> delay.u
events:
  - clk -> hold
solver: {method: auto, rtol: 1e-6, atol: 1e-6, max_step: 1e-2, final_time: 1}
record:
  on: clk
  signals:
    y: delay.y
    held: hold.y
