# The paper's study (Tar, Kovács, Takács et al.): the slave's tracking error for two cycle
# times of the digital controller, dt = 1e-4 s and 1e-3 s, and the tissue's friction
# parameters A_w, C_w around the "drastic friction" case (30 N).
#
# Run:   blocksim sweep diagrams/studies/friction_dt.yaml             (18 runs, ~10 min on 2 cores)
#        blocksim plot-sweep runs/friction_dt                          (heat map A_w x C_w per dt)
# Quick: blocksim sweep diagrams/studies/friction_dt.yaml --set final_time=10 --out runs/fdt10
study: 1
title: MRAC master-slave, tracking error against tissue friction and cycle time
diagram: ../mrac_master_slave.yaml
set:
  final_time: 30          # [s] as in the paper
  adaptive: 1             # the RFPT-based adaptive controller
grid:
  dt: [1e-4, 1e-3]        # [s] the two cycle times of the paper
  Aw: 20:40:3             # [N] 20, 30, 40
  Cw: 20:40:3             # [N] 20, 30, 40
metrics:
  e_after_5: max(after(5, abs(qM - qS)))     # [rad] worst slave tracking error after 5 s
  e_rms_after_5: rms(after(5, qM - qS))      # [rad] its RMS over the same window
  U_max: max(abs(U))                         # [V] largest motor voltage
out: runs/friction_dt
