# Stribeck friction, as a subsystem (use it with `type: stribeck`).
#
#   v = ν S q̇,   g(v) = Fc + (Fs − Fc) exp(−(v/vs)²)
#   F = −(g(v) sgn v + Fv v),   Q = ν S F
#
# The force falls from the stiction level Fs at rest to the Coulomb level Fc above the Stribeck
# velocity vs, then rises with the viscous term. It is the steady state of the LuGre model
# (lugre_friction with sigma2 = Fv). The jump of sgn v at v = 0 is a zero-crossing surface.
# Reference: B. Armstrong-Hélouvry, "Control of Machines with Friction", Kluwer, 1991;
# Armstrong-Hélouvry, Dupont, Canudas de Wit, Automatica 30(7):1083-1138, 1994 (eq. 3.3).
blocksim: 1
title: Stribeck friction
subsystem:
  category: friction
  doc: "Stribeck friction: F = −(sgn v (Fc + (Fs − Fc) exp(−(v/vs)²)) + Fv v), v = ν S q̇"
  parameters:
    Fc: {default: 1, doc: Coulomb force, unit: N}
    Fs: {default: 1.5, doc: stiction force, unit: N}
    vs: {default: 1e-3, doc: Stribeck velocity, unit: m/s}
    Fv: {default: 0.4, doc: viscous coefficient, unit: N·s/m}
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
  speed:  {type: gain, gain: nuS}
  law:    {type: expression, zero_crossing: true,
           expr: "-(sign(u1)*(Fc + (Fs - Fc)*exp(-(u1/vs)**2)) + Fv*u1)"}
  torque: {type: gain, gain: nuS}
links:
  - speed.y -> law.u1
  - law.y -> torque.u
