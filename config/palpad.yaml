# palpad on the real cell: KUKA LBR iiwa 7 R800 (Sunrise FRI 1.x), WSG 50 on Ethernet, two USB-wired
# fingertip sensors. Every key and its default: docs/configuration.md. Check with
#   palpad --check-config config/palpad.yaml
version: 1

api:
  socket: /run/palpa/palpad.sock   # systemd's palpad.socket passes this one already bound
  mode: "0660"
  group: palpa                     # members of group palpa may use palpactl
  max_line_bytes: 65536
  max_clients: 64
  client_write_buffer_bytes: 1048576

logging:
  level: info                      # SIGHUP re-reads it

realtime:
  priority: 80                     # SCHED_FIFO; the unit sets LimitRTPRIO=90
  mlockall: true                   # the unit sets LimitMEMLOCK=infinity

fri:
  local_address: 0.0.0.0
  port: 30200                      # FRIConfiguration.setPortOnRemote() in the robot application
  controller_address: 192.168.1.10 # the KUKA controller's KONI port
  send_period_ms: 2                # FRIConfiguration.setSendPeriodMilliSec()
  framing: "1.x"                   # Sunrise 1.11-1.16; "2.7" for Sunrise 2.7 (length + CRC-32)
  min_quality: good
  late_margin_ms: 0.5
  timeout_ms: 50

gripper:
  transport: tcp
  host: 192.168.1.20               # the WSG 50's factory address
  port: 1000
  timeout_ms: 1000
  auto_update_period_ms: 10
  force_limit: 40

fingers:
  - name: finger1
    transport: serial
    device: /dev/ttyUSB0
    baud: 1000000
    calibration: {model: network, file: fingers/finger1.net}
    timeout_ms: 50
    fault_time_ms: 200
  - name: finger2
    transport: serial
    device: /dev/ttyUSB1
    baud: 1000000
    calibration: {model: network, file: fingers/finger2.net}
    timeout_ms: 50
    fault_time_ms: 200

limits:
  max_grip_force: 15               # N
  joint_speed_limit: 0.5           # rad/s
  max_force: 30                    # N, either fingertip
  max_torque: 1.0                  # N*m, either fingertip

tool:
  R_f_g: [1, 0, 0,  0, 1, 0,  0, 0, 1]
  d_offset: 0.0                    # m, measure once with a gauge block

explorer:
  phases: [contact, rotate, squeeze, slide]
  contact_threshold: 0.10          # N
  rotate_grip_force: 8             # N: the level hold's grip, the least of the tilts
  rotate_grip_max: 12              # N: the most the tilts may ask for (20 % under max_grip_force)
  torsion_margin: 0.6              # share of the pads' torsional friction the tilts may use
  com_hang_bound: 0.025            # m: COM along gravity from the grasp line (unseen level)
  slide_grip_force: 3
  squeeze_max_force: 12
  on_abort: hold
  com_std_bound: 0.002             # m
  approach_speed: 0.001            # m/s
  pad_steps: 10
  pad_step: 0.000125               # m
  squeeze_steps: 10
  squeeze_step: 0.0003             # m
  step_hold: 0.6                   # s
  lift_height: 0.05                # m
  rotate_tilt_deg: 40
  pose_hold: 1.0                   # s
  grasp_offset: [0, 0, 0.15]       # m, grasp origin in the flange frame
  slide_speeds: [0.0025, 0.014]    # m/s
  slide_time: 2.0                  # s
  slide_hold: 2.0                  # s
  max_finger_age_ms: 100
  cell_wait_ms: 30000              # explore waits this long for a cell still coming up
  torsion_coefficient: 0.004       # m

store:
  database: /var/lib/palpa/palpa.db
  capture_dir: /var/lib/palpa/captures
  capture: true
  capture_max_bytes: 1073741824
