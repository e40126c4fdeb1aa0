%YAML:1.0
---
# Das et al. 2002, §VI-B.3 (Figs. 18-20) and §V-B (Fig. 10): the leader R1
# explores with its reactive obstacle avoider (no planned g(t)); R2 and R3
# hold the isosceles triangle 1.0 m behind it (SB12C, S13S23C) until R1 sees
# the boxes of a passage ahead, then switch to the in-line convoy (SB12C,
# SB23C) to pass it and back to the triangle once nothing has been ahead of
# R1 for clear_s. The team localizer goes pair-wise as the triangle flattens
# (an interior angle under 10 deg) or a box occludes a pair, and back.
#
# Geometry: the passage is 0.9 m wide (wall to wall) and 2.4 m long. One
# truck (0.3 m wide) passes with 0.3 m on each side; the triangle, its
# followers 1.0 m apart (1.3 m from outer side to outer side), does not fit.
# Keys: configs/README.md.
name: paper_passage

run:
  duration_s: 60
  seed: 1
  control_period_s: 0.05      # ΔT of the paper, 20 Hz
  physics_step_s: 0.002
  time_mode: lockstep
  lockstep_deadline_s: 1.0

# Defaults of every robot; a robot may override any key in its own truck/camera/collar.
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
  xi: 1.0                     # parabolic mirror
  fx_px: 180
  fy_px: 180
  cx_px: 320
  cy_px: 240
  skew: 0
  distortion: [0, 0, 0, 0]    # k1 k2 p1 p2 of cv::omnidir
  mount_height_m: 0.40
collar:
  radius_m: 0.10
  height_m: 0.20

robots:
  - {id: 1, color: red,   start: {x_m: 0.0,    y_m: 0.0,  theta_deg: 0}}
  - {id: 2, color: green, start: {x_m: -0.866, y_m: 0.5,  theta_deg: 0}}
  - {id: 3, color: blue,  start: {x_m: -0.866, y_m: -0.5, theta_deg: 0}}

colors:
  - {name: red,   y: [40, 220], u: [108, 148], v: [178, 218]}
  - {name: green, y: [40, 220], u: [59, 99],   v: [59, 99]}
  - {name: blue,  y: [40, 220], u: [178, 218], v: [108, 148]}

formations:
  initial: triangle
  on_obstacle: in_line
  switch_distance_m: 1.5      # R1 sees the passage's mouth 1.5 m ahead: the followers have ~5 s to fall in line
  ahead_half_angle_deg: 45
  clear_s: 5                  # R1 calls the passage clear 1.55 m past it; R3, 2.0 m behind, needs (0.45 + 1.0) / 0.3 ≈ 5 s more to be 1 m out before spreading
  shapes:
    - name: triangle          # isosceles, both followers 1.0 m from the leader (§VI-B.2)
      shape:
        - {robot: 1, x_m: 0.0,    y_m: 0.0}
        - {robot: 2, x_m: -0.866, y_m: 0.5}
        - {robot: 3, x_m: -0.866, y_m: -0.5}
      edges:
        - {from: 1, to: 2, controller: SBC}
        - {from: 1, to: 3, controller: SSC}
        - {from: 2, to: 3, controller: SSC}
    - name: in_line           # convoy behind the leader (§VI-B.3)
      shape:
        - {robot: 1, x_m: 0.0,  y_m: 0.0}
        - {robot: 2, x_m: -1.0, y_m: 0.0}
        - {robot: 3, x_m: -2.0, y_m: 0.0}
      edges:
        - {from: 1, to: 2, controller: SBC, l_m: 1.0, psi_deg: 180}
        - {from: 2, to: 3, controller: SBC, l_m: 1.0, psi_deg: 180}

gains:
  k1: 1.0                     # 1/s
  k2: 1.0                     # 1/s
  ko: 1.0                     # 1/s
  d_m: 0.1

switching:
  r1_m: 1.5
  r2_m: 3.0
  delta_safe_m: 0.8
  delta_o_m: 0.5
  dwell_s: 0.5
  hysteresis_m: 0.05

leader:
  mode: explorer
  explorer:
    speed_mps: 0.3
    avoid_distance_m: 0.6     # the walls are 0.45 m from R1's centre in the passage: a gentle centring, no stop
    max_turn_rate_deg_s: 28.6

obstacles:
  # The passage: two rows of boxes along x in [5.0, 7.4], wall faces at y = +-0.45.
  - {type: box, x_m: 5.4, y_m:  0.70, theta_deg: 0, length_m: 0.8, width_m: 0.5, height_m: 0.3}
  - {type: box, x_m: 6.2, y_m:  0.70, theta_deg: 0, length_m: 0.8, width_m: 0.5, height_m: 0.3}
  - {type: box, x_m: 7.0, y_m:  0.70, theta_deg: 0, length_m: 0.8, width_m: 0.5, height_m: 0.3}
  - {type: box, x_m: 5.4, y_m: -0.70, theta_deg: 0, length_m: 0.8, width_m: 0.5, height_m: 0.3}
  - {type: box, x_m: 6.2, y_m: -0.70, theta_deg: 0, length_m: 0.8, width_m: 0.5, height_m: 0.3}
  - {type: box, x_m: 7.0, y_m: -0.70, theta_deg: 0, length_m: 0.8, width_m: 0.5, height_m: 0.3}

sensing:
  pixel_noise: 2.0
  brightness_variation: 0.05
  corruption_fraction: 0.175  # paper: 15-20 % of frames

report:
  settle_s: 5
