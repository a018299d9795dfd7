# Written by tools/make_test_captures: the configuration palpad recorded this capture with.
version: 1
api:
  socket: /tmp/palpa-replay/palpad.sock
  mode: 432
logging:
  level: info
realtime:
  priority: false
  mlockall: true
fri:
  local_address: 127.0.0.1
  port: 52709
  controller_address: 127.0.0.2
  send_period_ms: 10
  framing: 1.x
  min_quality: fair
  late_margin_ms: 1.0
  timeout_ms: 100
gripper:
  timeout_ms: 1000
  auto_update_period_ms: 10
  force_limit: 40
  transport: tcp
  host: 127.0.0.1
  port: 38955
fingers:
- name: finger1
  transport: tcp
  calibration:
    model: linear
    file: ../../../config/fingers/sim1/K_sim1.txt
  host: 127.0.0.1
  port: 56797
- name: finger2
  transport: tcp
  calibration:
    model: network
    file: ../../../config/fingers/sim2/NET_FILE.txt
  host: 127.0.0.1
  port: 44811
limits:
  max_grip_force: 15
  joint_speed_limit: 0.5
  max_force: 30
  max_torque: 1.0
tool:
  R_f_g:
  - 0
  - 0
  - 1
  - -1
  - 0
  - 0
  - 0
  - -1
  - 0
  d_offset: -0.008
explorer:
  phases:
  - contact
  - squeeze
  contact_threshold: 0.1
  rotate_grip_force: 8
  rotate_grip_max: 12
  torsion_margin: 0.6
  com_hang_bound: 0.025
  slide_grip_force: 3
  squeeze_max_force: 12
  on_abort: hold
  com_std_bound: 0.002
  approach_speed: 0.01
  pad_steps: 10
  pad_step: 0.000125
  squeeze_steps: 4
  squeeze_step: 0.0003
  step_hold: 0.3
  lift_height: 0.05
  rotate_tilt_deg: 40
  pose_hold: 1.0
  grasp_offset:
  - 0
  - 0
  - 0.2
  slide_speeds:
  - 0.0025
  - 0.014
  slide_time: 2.0
  slide_hold: 2.0
  max_finger_age_ms: 100
  cell_wait_ms: 30000
  torsion_coefficient: 0.004
  pad_k: 5.3e6
  pad_n: 2.0
store:
  database: /tmp/palpa-replay/palpa.db
  capture_dir: /tmp/palpa-replay/captures
  capture: true
  capture_max_bytes: 268435456
