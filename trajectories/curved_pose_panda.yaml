# A curved pose task on a Franka Panda (base at the cell origin): the TCP follows a 40 deg arc
# of radius 0.5 m around the base in the horizontal plane z = 0.35 m (arc length ~0.349 m)
# while the tool, pointing down, turns 30 deg about its own axis (7.5 deg per piece).
version: 1
name: curved_pose_panda
description: Horizontal 40 deg arc (r = 0.5 m, z = 0.35 m) with a 30 deg tool rotation, toppra timing
task_frame: panda_hand_tcp
kind: pose                # m = 6: position and orientation constrained; 1 DoF of redundancy
q0: ik                    # solved from the first pose when a robot is given
ik_seed: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]   # [rad]
path:
  waypoints:              # position [m], orientation quaternion [qx, qy, qz, qw] (scalar last)
    - position: [0.4698463104, -0.1710100717, 0.35]
      orientation: [1.0, 0.0, 0.0, 0.0]
    - position: [0.4924038765, -0.0868240888, 0.35]
      orientation: [0.9978589232, -0.06540312923, 0.0, 0.0]
    - position: [0.5, 0.0, 0.35]
      orientation: [0.9914448614, -0.1305261922, 0.0, 0.0]
    - position: [0.4924038765, 0.0868240888, 0.35]
      orientation: [0.9807852804, -0.195090322, 0.0, 0.0]
    - position: [0.4698463104, 0.1710100717, 0.35]
      orientation: [0.9659258263, -0.2588190451, 0.0, 0.0]
timing:
  kind: toppra
  max_speed: 0.15               # [m/s]   |TCP velocity|
  max_acceleration: 0.3         # [m/s^2] |TCP acceleration|
  max_angular_speed: 0.5        # [rad/s]
  max_angular_acceleration: 1.0 # [rad/s^2]
