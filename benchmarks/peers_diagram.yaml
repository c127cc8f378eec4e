blocksim: 1
title: Sampled PD control of a mass-spring-damper (peer benchmark)
description: >
  The diagram of benchmarks/peers.py, built the same way in bdsim and PathSim there.
  Plant m x'' = u - c x' - k x (two integrators, gains, a sum); reference r = sin(2 pi f t);
  the error r - x is sampled every T by a sample-and-hold, a unit delay keeps the previous
  sample, and the discrete PD law u_k = Kp e_k + Kd (e_k - e_{k-1}) / T is held between ticks.
  r(0) = x(0) = 0, so the sample at t = 0 equals the hold's initial value 0.
context:
  T: 1e-4          # controller period [s]
  m: 1.0           # mass [kg]
  c: 2.0           # damping [N s/m]
  k: 100.0         # stiffness [N/m]
  Kp: 200.0        # proportional gain [N/m]
  Kd: 20.0         # derivative gain [N s/m]
  f: 1.0           # reference frequency [Hz]
  tf: 10           # final time [s]
blocks:
  ref:    {type: sine, amplitude: 1, frequency: 2*pi*f}
  err:    {type: sum, signs: "+-"}
  clk:    {type: clock, period: T, offset: 0}
  hold:   {type: samphold}
  prev:   {type: unit_delay}
  diff:   {type: sum, signs: "+-"}
  kp:     {type: gain, gain: Kp}
  kd:     {type: gain, gain: Kd/T}
  ctrl:   {type: sum, signs: "++"}
  force:  {type: sum, signs: "+--"}
  invm:   {type: gain, gain: 1/m}
  vel:    {type: integrator, initial: 0}
  pos:    {type: integrator, initial: 0}
  damp:   {type: gain, gain: c}
  spring: {type: gain, gain: k}
links:
  - ref.y -> err.u1
  - pos.y -> err.u2, spring.u
  - err.y -> hold.u
  - hold.y -> prev.u, diff.u1, kp.u
  - prev.y -> diff.u2
  - diff.y -> kd.u
  - kp.y -> ctrl.u1
  - kd.y -> ctrl.u2
  - ctrl.y -> force.u1
  - damp.y -> force.u2
  - spring.y -> force.u3
  - force.y -> invm.u
  - invm.y -> vel.u
  - vel.y -> pos.u, damp.u
events:
  - clk -> hold
  - clk -> prev
solver: {method: RK4, step: T, final_time: tf}
record:
  every: 0.01
  signals:
    x: pos.y
    v: vel.y
    u: ctrl.y
