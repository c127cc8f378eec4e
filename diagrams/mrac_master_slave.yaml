# The paper's simulation (Tar, Kovács, Takács et al., "Novel Design of a Model Reference
# Adaptive Controller for Soft Tissue Operations"), as written out in ../shared/MODEL.md.
#
#   master (continuous):  nominal q^N -> surgeon (PD, eq. 1) -> master arm with the
#                          reference material's linear drag (eq. 2)
#   slave controller (digital, one clock of period dt, behind sample-and-holds):
#                          PID-type kinematic policy (eq. 5) -> RFPT deformer (eqs. 7-8)
#                          -> approximate inverse model (eq. 6) -> held voltage U
#                          the deformer's past values come through a continuous time delay
#                          of one cycle (its own output) and a sample of the realized q̈^S
#   slave plant (continuous): DC motor (eq. 3) cutting the soft tissue (eq. 4)
#
# Run:  blocksim run diagrams/mrac_master_slave.yaml --plot
#       blocksim run diagrams/mrac_master_slave.yaml --set dt=1e-3 --set adaptive=0
blocksim: 1
title: RFPT-based MRAC of a master-slave system for soft tissue cutting
context:
  # nominal trajectory (not given by the paper; MODEL.md's choice), at the motor axle
  qN_amp: 10          # [rad]
  qN_omega: 0.3       # [rad/s]
  # the controller's clock
  dt: 1e-4            # [s] cycle time of the digital controller (the paper: 1e-4 and 1e-3)
  final_time: 30      # [s]
  # geometry (shared by master, slave and the controller's model)
  nu: 0.1             # gear ratio
  S: 0.05             # [m] arm length
  # master: surgeon and reference material
  Lambda_M: 2         # [1/s]
  I_M: 20             # [kg m^2] master arm inertia
  C_id: 1.2e4         # [N s/m] linear drag of the reference material
  # slave controller
  Lambda_S: 1         # [1/s]
  Kc: 1e8
  Bc: -1
  Ac: 1e-9
  adaptive: 1         # 1: RFPT deformation on; 0: the approximate model alone
  # tissue ("drastic friction" case)
  Aw: 30              # [N]
  Bw: 0.2
  Cw: 30              # [N]
  Dw: 0.2
  # DC motor
  R: 1                # [Ohm]
  L: 0.5              # [H]
  Theta: 0.01         # [kg m^2]
  b: 0.1              # [N m s/rad]
  K: 0.01             # [N m/A]
  m: 0.01             # [kg]
  g: 9.81             # [m/s^2]

blocks:
  # ---- master side (continuous) -----------------------------------------------------------
  qN:       {type: signal, expr: "qN_amp*sin(qN_omega*t)"}
  qdN:      {type: signal, expr: "qN_amp*qN_omega*cos(qN_omega*t)"}
  qddN:     {type: signal, expr: "-qN_amp*qN_omega**2*sin(qN_omega*t)"}
  surgeon:  {type: pd_tracking, Lambda: Lambda_M}                 # eq. (1)
  T_ctrl:   {type: gain, gain: I_M}                               # T^M_ctrl = I q̈^M_Des
  drag_M:   {type: linear_drag, C: C_id, nu: nu, S: S}            # eq. (2)
  T_M:      {type: sum, signs: "++"}
  master:   {type: inertia, I: I_M}                               # q̈^M = (T_ctrl + T_drag)/I

  # ---- slave controller (digital) ---------------------------------------------------------
  clk:      {type: clock, period: dt, offset: 0}
  e_M:      {type: sum, signs: "+-"}                              # q^M - q^S
  e_int:    {type: integrator}                                    # e_I = ∫(q^M - q^S)
  h_qM:     {type: samphold}
  h_qdM:    {type: samphold}
  h_qddM:   {type: samphold}
  h_qS:     {type: samphold}
  h_qdS:    {type: samphold}
  h_eI:     {type: samphold}
  h_qddS:   {type: samphold}                                      # f(q̈Req_n): realized q̈^S over the last cycle
  pid:      {type: pid_tracking, Lambda: Lambda_S}                # eq. (5)
  rfpt:     {type: rfpt_deformer, Kc: Kc, Bc: Bc, Ac: Ac, enabled: adaptive}   # eqs. (7)-(8)
  past_req: {type: time_delay, delay: dt, initial: 0}             # continuous time delay: q̈Req_n
  h_req:    {type: samphold}
  inverse:  {type: dc_motor_inverse, R: R, K: K, Theta: Theta, b: b, m: m, g: g, S: S, nu: nu,
             C: C_id}                                             # eq. (6)

  # ---- slave plant (continuous) -----------------------------------------------------------
  motor:    {type: dc_motor, R: R, L: L, Theta: Theta, b: b, K: K, m: m, g: g, S: S, nu: nu}  # eq. (3)
  tissue:   {type: tissue_friction, Aw: Aw, Bw: Bw, Cw: Cw, Dw: Dw, nu: nu, S: S}             # eq. (4)
  drag_model: {type: linear_drag, C: C_id, nu: nu, S: S}          # what the controller's model predicts

links:
  # master
  - qN.y -> surgeon.q_ref
  - qdN.y -> surgeon.qd_ref
  - qddN.y -> surgeon.qdd_ref
  - master.q -> surgeon.q, e_M.u1, h_qM.u
  - master.qd -> surgeon.qd, drag_M.qd, h_qdM.u
  - master.qdd -> h_qddM.u
  - surgeon.qdd_des -> T_ctrl.u
  - T_ctrl.y -> T_M.u1
  - drag_M.Q -> T_M.u2
  - T_M.y -> master.T
  # controller
  - motor.q -> e_M.u2, h_qS.u
  - motor.qd -> h_qdS.u, tissue.qd, drag_model.qd
  - motor.qdd -> h_qddS.u
  - e_M.y -> e_int.u
  - e_int.y -> h_eI.u
  - h_qM.y -> pid.q_ref
  - h_qdM.y -> pid.qd_ref
  - h_qddM.y -> pid.qdd_ref
  - h_qS.y -> pid.q, inverse.q
  - h_qdS.y -> pid.qd, inverse.qd
  - h_eI.y -> pid.e_int
  - pid.qdd_des -> rfpt.desired
  - h_qddS.y -> rfpt.response
  - rfpt.y -> past_req.u, inverse.qdd_req
  - past_req.y -> h_req.u
  - h_req.y -> rfpt.previous
  # plant
  - inverse.U -> motor.U
  - tissue.Q -> motor.Q_ext

events:
  - clk -> h_qM, h_qdM, h_qddM, h_qS, h_qdS, h_eI, h_qddS, h_req

# RK4 with one step per controller cycle (h = dt): the clock restarts the solver every cycle
# anyway. At dt = 1e-3 over 5 s it agrees with ODEPACK's LSODA at rtol 1e-10 to 1e-7 rad,
# where LSODA at the paper's rtol 1e-6 is off by 4.8e-4 rad (docs/reproduction.md). The
# paper's LSodar is LSODA with root finding: --solver LSODA (interpreted); blocksim's
# automatic method, compiled: --solver auto.
solver: {method: RK4, step: dt, rtol: 1e-6, atol: 1e-6, max_step: 1e-2, final_time: final_time}

record:
  every: 1e-3           # one sample per millisecond (at the ticks: post-event values)
  signals:
    qN: qN.y
    qM: master.q
    qS: motor.q
    qdM: master.qd
    qdS: motor.qd
    qddM: master.qdd
    qdd_des: pid.qdd_des
    qdd_req: rfpt.y
    qddS: motor.qdd
    Qe: motor.Qe
    U: inverse.U
    Q_ext: tissue.Q
    Q_ext_model: drag_model.Q

# The paper's figures (MODEL.md, end): `blocksim run ... --plot` draws those this run provides;
# `blocksim run diagrams/mrac_master_slave.yaml --figures` makes both runs and draws all eleven.
figures:
  fig01:
    title: "Fig. 1: master tracking (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - {ylabel: "q [rad]", lines: {"q^N nominal": qN, "q^M master": qM}}
      - {ylabel: "q^N - q^M [rad]", lines: {"master tracking error": qN - qM}}
  fig02: &slave_tracking
    title: "Fig. 2: slave tracking (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - {ylabel: "q [rad]", lines: {"q^M master": qM, "q^S slave": qS}}
      - {ylabel: "q^M - q^S [rad]", lines: {"slave tracking error": qM - qS}}
  fig03: &phase
    title: "Fig. 3: phase trajectories (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - xlabel: "q [rad]"
        ylabel: "dq/dt [rad/s]"
        lines: {"master": {x: qM, y: qdM}, "slave": {x: qS, y: qdS}}
  fig04:
    title: "Fig. 4: velocity and drag torques at the motor axle (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - {ylabel: "dq^S/dt [rad/s]", lines: {"dq^S/dt": qdS}}
      - ylabel: "1000 x torque [N m]"
        lines: {"1000 x reference-model drag (eq. 2)": 1000*Q_ext_model,
                "1000 x tissue, actual (eq. 4)": 1000*Q_ext}
      - {ylabel: "1000 x torque [N m]", lines: {"1000 x tissue, actual (eq. 4)": 1000*Q_ext}}
  fig05:
    title: "Fig. 5: RFPT adaptivity: accelerations (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - ylabel: "q'' [rad/s^2]"
        lines: {"q''^M master": qddM, "q''^Des desired": qdd_des, "q''^Req deformed": qdd_req,
                "q''^S realized": qddS}
  fig06: &torque
    title: "Fig. 6: electromagnetic torque of the slave motor (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - {ylabel: "Q_e [N m]", lines: {Q_e: Qe}}
  fig07: &voltage
    title: "Fig. 7: control voltage of the slave motor (dt = {dt} s)"
    context: {dt: 1e-4}
    panels:
      - {ylabel: "U [V]", lines: {U: U}}
  fig08:
    <<: *slave_tracking
    title: "Fig. 8 (= Fig. 2 at dt = {dt} s): slave tracking"
    context: {dt: 1e-3}
  fig09:
    <<: *torque
    title: "Fig. 9 (= Fig. 6 at dt = {dt} s): electromagnetic torque"
    context: {dt: 1e-3}
  fig10:
    <<: *voltage
    title: "Fig. 10 (= Fig. 7 at dt = {dt} s): control voltage"
    context: {dt: 1e-3}
  fig11:
    <<: *phase
    title: "Fig. 11 (= Fig. 3 at dt = {dt} s): phase trajectories"
    context: {dt: 1e-3}
  friction_curve:
    title: "Drag against speed: the tissue slips, the reference material does not (dt = {dt} s)"
    panels:
      - xlabel: "dq^S/dt [rad/s]"
        ylabel: "tissue torque [N m]"
        lines: {"tissue (eq. 4)": {x: qdS, y: Q_ext}}
      - xlabel: "dq^S/dt [rad/s]"
        ylabel: "reference torque [N m]"
        lines: {"reference material, linear drag (eq. 2)": {x: qdS, y: Q_ext_model}}
