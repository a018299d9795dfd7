# palpad against palpa-sim on loopback, with the simulator's ports fixed here (palpa-sim
# --runtime-dir DIR also writes a complete DIR/palpad.yaml with the ports it chose). Relative paths
# resolve against this file's folder. Every key: docs/configuration.md.
version: 1

api:
  socket: /tmp/palpa-sim/palpad.sock
  mode: "0660"

logging:
  level: info

realtime:
  priority: off
  # Locked as on the cell: a page of palpad paged out while idle (proactive reclaim) is a disk read
  # in the middle of a cycle when it is next run. Where refused, palpad says so and runs on.
  mlockall: true

fri:
  local_address: 127.0.0.1
  port: 30200
  # The simulated controller sends from 127.0.0.2 with the client's port number (protocols.md §5).
  controller_address: 127.0.0.2
  send_period_ms: 5
  framing: "1.x"
  # palpa-sim shares the CPU with palpad: a brief FAIR is the machine, not the link.
  min_quality: fair
  late_margin_ms: 1.0
  timeout_ms: 100

gripper:
  transport: tcp
  host: 127.0.0.1
  port: 11000
  timeout_ms: 1000
  auto_update_period_ms: 10
  force_limit: 40

# The simulated fingers' calibrations (config/fingers/generate_sim_fingers.py): finger 1 the linear
# 6×25 matrix, finger 2 the NET_FILE network (which computes its K_sim2.txt matrix). palpa-sim's
# fingertips use these same files for their forward model.
fingers:
  - name: finger1
    transport: tcp
    host: 127.0.0.1
    port: 11001
    calibration: {model: linear, file: fingers/sim1/K_sim1.txt}
  - name: finger2
    transport: tcp
    host: 127.0.0.1
    port: 11002
    calibration: {model: network, file: fingers/sim2/NET_FILE.txt}

limits:
  max_grip_force: 15
  joint_speed_limit: 0.5
  max_force: 30
  max_torque: 1.0

# The simulated arm's tool (docs/sim.md, Arm): R_f→g of the test traces, d_f = width − 8 mm.
tool:
  R_f_g: [0, 0, 1, -1, 0, 0, 0, -1, 0]
  d_offset: -0.008

explorer:
  phases: [contact, rotate, squeeze, slide]
  contact_threshold: 0.10
  rotate_grip_force: 8             # N: the level hold's grip, the least of the tilts
  rotate_grip_max: 12              # N: the most the tilts may ask for (20 % under max_grip_force)
  torsion_margin: 0.6              # share of the pads' torsional friction the tilts may use
  com_hang_bound: 0.025            # m: COM along gravity from the grasp line (unseen level)
  slide_grip_force: 3
  squeeze_max_force: 12
  on_abort: hold
  com_std_bound: 0.002
  approach_speed: 0.001            # m/s
  pad_steps: 10
  pad_step: 0.000125               # m
  squeeze_steps: 10
  squeeze_step: 0.0003             # m
  step_hold: 0.6                   # s
  lift_height: 0.05                # m
  rotate_tilt_deg: 40
  pose_hold: 1.0                   # s
  grasp_offset: [0, 0, 0.20]       # m, grasp origin in the flange frame
  slide_speeds: [0.0025, 0.014]    # m/s
  slide_time: 2.0                  # s
  slide_hold: 2.0                  # s
  max_finger_age_ms: 100
  cell_wait_ms: 30000              # explore waits this long for a cell still coming up
  torsion_coefficient: 0.004       # m
  pad_k: 5.3e6                     # N/m^n: palpa-sim's pads (config/catalog.yaml)
  pad_n: 2.0

store:
  database: /tmp/palpa-sim/palpa.db
  capture_dir: /tmp/palpa-sim/captures
  capture: true
  capture_max_bytes: 268435456
