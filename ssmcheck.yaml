# ssmcheck project of this repository, also the example the wheel bundles (`ssmcheck demo` runs
# it from anywhere; `ssmcheck init` starts a new one). Paths and globs are relative to this file.
version: 1
robot: panda                     # catalog name (ssmcheck robot list) or a URDF path
cell:                            # ssmcheck.cell.CellSettings; lengths [m], times [s]
  ssm:
    a_max: 3.0                   # [m/s^2] maximum robot deceleration
    T_r: 0.15                    # [s] reaction time (>= sensor latency + control period)
    C: 0.05                      # [m] intrusion distance
    Z_d: 0.05                    # [m] human position uncertainty
    Z_r: 0.02                    # [m] robot position uncertainty
  sensor_latency: 0.02           # [s]
  control_period: 0.01           # [s]
  gaps:                          # human motion assumptions (docs/robust-planner.md)
    v_h_max: 2.0                 # [m/s] no human point faster (ISO 13855)
    a_h_max: 20.0                # [m/s^2] the person's velocity changes at most this fast
mpc:                             # ssmcheck.control.nmpc.MpcSettings
  horizon: 8                     # N, as in the paper
controllers: [mpc]
scenarios:
  - trajectories: [trajectories/reel_insertion_panda.yaml]
    humans:
      - human_traces/nobody.csv
      - human_traces/elbow_hinder.csv
      - human_traces/ee_hinder.csv
      - human_traces/handover_0.csv   # real Vicon recording (MIT), see human_traces/README.md
    controller: mpc
gate:
  max_regression: 0.05           # [-] fail when an execution time grows by more than 5 %
