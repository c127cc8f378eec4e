# A mass on a moving belt, held by a spring and a damper: Coulomb friction makes it stick to
# the belt, then slip back, again and again (stick-slip).
#
#   m x'' = -k x - c x' + F,   F = friction of the relative velocity v_rel = x' - v_belt:
#   slipping: F = -Fc sgn(v_rel);  stuck: F balances the applied force -k x - c x' up to Fs
#
# A true sign(v_rel) switches back and forth at v_rel = 0 for ever (blocksim stops such a run
# with "zero crossings chatter", naming the block). Here the friction law is Karnopp's
# (karnopp_friction with applied_force: true): a stuck mode within |v_rel| < dv that holds
# the mass to the belt exactly while the spring pulls less than Fs, as the field does it.
# Run:  blocksim run diagrams/examples/belt_stick_slip.yaml --plot
blocksim: 1
title: Mass on a belt with Coulomb stick-slip (Karnopp)
context:
  m: 1.0       # [kg]
  k: 1.0       # [N/m]
  c: 0.05      # [N s/m]
  Fc: 1.0      # [N] sliding force
  Fs: 1.5      # [N] stiction (breakaway) force
  v_belt: 0.5  # [m/s]
  final_time: 30
blocks:
  v:     {type: integrator, initial: 0}
  x:     {type: integrator, initial: 0}
  v_rel: {type: expression, inputs: 1, expr: "u1 - v_belt"}
  Fa:    {type: expression, inputs: 2, expr: "-k*u1 - c*u2"}
  fric:  {type: karnopp_friction, Fc: Fc, Fs: Fs, dv: 1e-10, applied_force: true, nu: 1, S: 1}
  acc:   {type: expression, inputs: 2, expr: "(u1 + u2)/m"}
links:
  - v.y -> x.u
  - v.y -> v_rel.u1
  - v_rel.y -> fric.qd
  - x.y -> Fa.u1
  - v.y -> Fa.u2
  - Fa.y -> fric.Fa
  - Fa.y -> acc.u1
  - fric.F -> acc.u2
  - acc.y -> v.u
solver: {method: RK45, final_time: final_time, rtol: 1e-9, atol: 1e-12, max_step: 0.05}
record:
  every: 0.01
  signals: {x: x.y, v: v.y, F: fric.F}
figures:
  belt:
    title: Stick-slip on a belt
    panels:
      - {ylabel: "v [m/s]", lines: {v: v}}
      - {ylabel: "x [m]", lines: {x: x}}
