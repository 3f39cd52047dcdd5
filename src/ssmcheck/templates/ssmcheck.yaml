# ssmcheck project of this cell: `ssmcheck check` simulates every scenario below with the NMPC
# planner and verifies every sample against ISO/TS 15066 speed and separation monitoring;
# `ssmcheck gate` also compares execution times with reports/baseline.json (the CI job runs it).
# Paths and globs are relative to this file. Units: lengths [m], times [s], speeds [m/s].
version: 1

# The robot: a catalog name (`ssmcheck robot list`) or the path of your URDF.
robot: panda

# Cell parameters of ISO/TS 15066 eq. (6). Measure them for your cell; do not copy these.
cell:
  ssm:
    a_max: 3.0                   # [m/s^2] guaranteed robot deceleration
    T_r: 0.15                    # [s] reaction time (>= sensor latency + control period)
    C: 0.05                      # [m] intrusion distance
    Z_d: 0.05                    # [m] uncertainty of the human position (the sensor)
    Z_r: 0.02                    # [m] uncertainty of the robot position
  sensor_latency: 0.02           # [s] age of a human measurement when the controller gets it
  control_period: 0.01           # [s]

mpc:
  horizon: 8                     # NMPC horizon N (steps of control_period)

controllers: [mpc]               # mpc | scaling (the baseline) | nominal

# The scenario matrix: every trajectory x every recorded human x every controller.
# Trajectory format: `ssmcheck trajectory inspect FILE`; human traces: canonical CSV or a
# Vicon export (`ssmcheck human inspect FILE`, `ssmcheck human convert IN OUT`).
scenarios:
  - trajectories: [trajectories/*.yaml]
    humans: [human_traces/*.csv]

# Fail the gate when an execution time grows by more than this fraction of its baseline.
gate:
  max_regression: 0.05           # [-]
