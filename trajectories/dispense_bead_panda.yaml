# A dispensing bead recorded as a timed CSV (e.g. exported from a teach-in). The samples
# define the path; their times define the nominal timing (mean speed between samples).
version: 1
name: dispense_bead_panda
description: S-shaped bead in the plane z = 0.30 m from a timed CSV (41 samples, 4 s, tool down)
task_frame: panda_hand_tcp
kind: pose
q0: ik
ik_seed: [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]   # [rad]
path:
  csv: dispense_bead_panda.csv    # relative to this file
timing:
  kind: csv                       # the CSV's times (the default for a CSV path)
