# The paper's linear reel insertion (Pupa & Secchi, Sec. IV-B) on a Franka Panda whose base
# is at the cell origin: the tool centre point moves 0.30 m along +x at constant speed.
version: 1
name: reel_insertion_panda
description: Linear reel insertion, 0.30 m along +x at 0.05 m/s (paper Sec. IV-B, Panda stand-in)
task_frame: panda_hand_tcp
kind: position            # m = 3: only the TCP position is constrained; 4 DoF of redundancy
# Solved once with ssmcheck.path.ik.solve_ik seeded at [0, -0.3, 0, -2.2, 0, 1.9, 0.785];
# FK(q0) is within 1e-10 m of the first waypoint. [rad], panda_joint1 ... panda_joint7
q0: [0.0, -0.4269514441, 0.0, -2.301399793, 0.0, 1.765771976, 0.785]
path:
  waypoints:              # [m], cell frame
    - position: [0.40, 0.00, 0.40]
    - position: [0.70, 0.00, 0.40]
timing:
  kind: constant
  sdot_hat: 0.05          # [m/s] -> nominal duration 6 s
