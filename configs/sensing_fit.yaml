%YAML:1.0
---
# The run tools/formation_sensing_fit measures the rendered vision on
# (DESIGN.md "Geometric sensing"): the paper's trucks, camera and collars;
# four followers in a fan behind a leader driving a wide circle, so that
# every robot sees teammates from 0.5 m to 3.5 m and at every bearing, with
# the paper's share of corrupted frames.
#   formation_sim configs/sensing_fit.yaml --inproc --log fit.lcm
#   formation_sensing_fit fit.lcm --print
# Keys: configs/README.md.
name: sensing_fit

run:
  duration_s: 40
  seed: 1
  control_period_s: 0.05
  physics_step_s: 0.002
  time_mode: lockstep
  lockstep_deadline_s: 1.0

truck:
  length_m: 0.5
  width_m: 0.3
  mass_kg: 3.0
  wheelbase_m: 0.33
  max_steering_deg: 30
  max_speed_mps: 1.0
  max_accel_mps2: 1.0
  velocity_time_constant_s: 0.15
camera:
  width_px: 640
  height_px: 480
  xi: 1.0
  fx_px: 180
  fy_px: 180
  cx_px: 320
  cy_px: 240
  skew: 0
  distortion: [0, 0, 0, 0]
  mount_height_m: 0.40
collar:
  radius_m: 0.10
  height_m: 0.20

robots:
  - {id: 1, color: red,    start: {x_m: 0.0,  y_m: 0.0,  theta_deg: 0}}
  - {id: 2, color: green,  start: {x_m: -0.6, y_m: 0.3,  theta_deg: 0}}
  - {id: 3, color: blue,   start: {x_m: -1.2, y_m: -0.9, theta_deg: 0}}
  - {id: 4, color: yellow, start: {x_m: -2.0, y_m: 1.2,  theta_deg: 0}}
  - {id: 5, color: violet, start: {x_m: -3.0, y_m: -1.0, theta_deg: 0}}

formations:
  shapes:
    - name: fan
      shape:
        - {robot: 1, x_m: 0.0,  y_m: 0.0}
        - {robot: 2, x_m: -0.6, y_m: 0.3}
        - {robot: 3, x_m: -1.2, y_m: -0.9}
        - {robot: 4, x_m: -2.0, y_m: 1.2}
        - {robot: 5, x_m: -3.0, y_m: -1.0}
      edges:
        - {from: 1, to: 2, controller: SBC}
        - {from: 1, to: 3, controller: SBC}
        - {from: 1, to: 4, controller: SBC}
        - {from: 1, to: 5, controller: SBC}

gains: {k1: 1.0, k2: 1.0, ko: 1.0, d_m: 0.1}

leader:
  segments:
    - {type: circle, radius_m: 4.0, speed_mps: 0.3, duration_s: 40}

sensing:
  corruption_fraction: 0.175

report:
  settle_s: 5
