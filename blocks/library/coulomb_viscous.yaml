# Coulomb + viscous friction, as a subsystem (use it with `type: coulomb_viscous`).
#
#   v = ν S q̇,   F = −(Fc sgn v + Fv v),   Q = ν S F
#
# The sign's jump at v = 0 is a zero-crossing surface (the engine locates it), so the solver
# never integrates across it. A body pushed by less than Fc chatters around v = 0 with this
# law (the classic Coulomb problem): use karnopp_friction or lugre_friction for sticking.
# Reference: B. Armstrong-Hélouvry, P. Dupont, C. Canudas de Wit, "A survey of models,
# analysis tools and compensation methods for the control of machines with friction",
# Automatica 30(7):1083-1138, 1994 (section 3, "static friction models").
blocksim: 1
title: Coulomb + viscous friction
subsystem:
  category: friction
  doc: "Coulomb + viscous friction: F = −(Fc sgn v + Fv v), v = ν S q̇, Q = ν S F"
  parameters:
    Fc: {default: 10, doc: Coulomb force, unit: N}
    Fv: {default: 100, doc: viscous coefficient, unit: N·s/m}
    nu: {default: 0.1, doc: "gear ratio (tool speed v = ν S q̇)"}
    S:  {default: 0.05, doc: arm length, unit: m}
  inputs:
    qd: {to: speed.u, doc: "angular velocity at the motor axle [rad/s]"}
  outputs:
    Q: {from: torque.y, doc: "torque on the motor axle [N·m]"}
    F: {from: law.y, doc: "force at the tool [N]"}
context:
  nuS: nu*S
blocks:
  speed:  {type: gain, gain: nuS}                                        # v = ν S q̇  [m/s]
  law:    {type: expression, expr: "-(Fc*sign(u1) + Fv*u1)", zero_crossing: true}
  torque: {type: gain, gain: nuS}                                        # Q = ν S F
links:
  - speed.y -> law.u1
  - law.y -> torque.u
