%YAML:1.0
---
# The leader-following experiment of paper_leader_following.yaml (Das et al.
# 2002, §VI-B.2) on real Clodbuster trucks: one formation_bridge per truck
# (camera -> R<i>.IMAGE, R<i>.CMD -> serial radio) beside one
# `formation_node --clock wall` per robot. The bridge section is the truck's
# calibration; measure yours (README.md, "Driving a real truck").
# Keys: configs/README.md.
name: clodbuster_bridge

run:
  duration_s: 90
  seed: 1
  control_period_s: 0.05
  physics_step_s: 0.002
  time_mode: lockstep

robots:
  - {id: 1, color: red,   start: {x_m: 0.0,  y_m: 0.0, theta_deg: 0}}
  - {id: 2, color: green, start: {x_m: -0.6, y_m: 0.0, theta_deg: 0}}

colors:
  - {name: red,   y: [40, 220], u: [108, 148], v: [178, 218]}
  - {name: green, y: [40, 220], u: [59, 99],   v: [59, 99]}

formations:
  shapes:
    - name: follow
      shape:
        - {robot: 1, x_m: 0.0,  y_m: 0.0}
        - {robot: 2, x_m: -0.6, y_m: 0.0}
      edges:
        - {from: 1, to: 2, controller: SBC, l_m: 0.6, psi_deg: 180}

gains: {k1: 1.0, k2: 1.0, ko: 1.0, d_m: 0.1}

leader:
  segments:
    - {type: circle, radius_m: 1.05, speed_mps: 0.4, duration_s: 90}

sensing:
  corruption_fraction: 0.175

faults:
  - {type: restrain, robot: 2, start_s: 65, end_s: 70}

report:
  settle_s: 5

bridge:
  watchdog_s: 0.25               # no fresh command this long = stop
  serial:
    device: /dev/ttyUSB0         # better a /dev/serial/by-id/ link; --serial overrides
    baud: 115200
    reconnect_period_s: 1.0
    resend_period_s: 0.1
  video:
    source: /dev/video0          # or "0", or a recorded video file; --video overrides
    frame_rate_hz: 0             # 0 = the camera's own rate
    size_mismatch: refuse        # the calibration above is for 640 x 480
    loop: false
    jpeg_quality: 90
  drive:
    throttle_per_mps: 100        # command units per m/s above the dead band
    throttle_dead_band: 10       # the ESC does not move the truck below this
    min_speed_mps: 0.02
    max_forward_throttle: 127
    max_reverse_throttle: 80
    full_scale_steering_deg: 0   # 0 = the truck's max steering angle (30°)
    max_steering_command: 127
    steering_trim: 0
    invert_steering: false
