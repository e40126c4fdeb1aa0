%YAML:1.0
---
# Das et al. 2002, §VI-B.2 (Figs. 14-15): three Clodbuster trucks in an
# isosceles triangle, both followers 1.0 m from the leader, on a circle,
# with the centralized observer (§V-B team localizer, TEAM.POSE) and a pure
# feedback controller; 17.5 % of the frames corrupted (paper: 15-20 %).
# The leader drives 1.5 m straight, then 34 s on a left circle of radius
# 2.5 m at 0.3 m/s (ω1 = 0.12 rad/s, 0.65 of a lap), then stands (the last 9 s). Radius: the inner
# follower (R2, on the left) turns on about 2.1 m, the outer (R3) on 3.1 m
# at 0.37 m/s, both well above the truck's minimum turning radius
# (0.33 / tan 30° = 0.57 m) and within its 1 m/s.
# Why SB12C for R2 and S13S23C for R3 (as paper_switching.yaml): the paper
# gives the shape ("an isosceles triangle where both followers maintained a
# distance of 1.0 m from the leader") but not the controllers; with the
# centralized observer every relative state of the team is known in R1's
# frame, which is what the centralized S13S23C of eqs. 20-21 needs (l13 and
# l23 of R3, with R2 following R1 by SB12C), and it is the triangle of §IV
# that the paper's other three-robot runs use. Both l12 and l13 are held at
# 1.0 m (Fig. 15 plots exactly these two), l23 at 1.0 m (the shape's).
# Pure feedback: estimators.controller_input: team_localizer gives the
# controllers the relative state of TEAM.POSE (§V-B) and no leader velocity,
# so while the leader moves at v1 the separation error settles where the
# feedback k1 (l_des - l) balances the leader's -v1 cos(psi) of eq. 2 (the
# paper: "the actual separation distance is always greater than that desired
# during motion"). No obstacles. Keys: configs/README.md.
name: paper_triangle_circle

run:
  duration_s: 48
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
  shapes:
    - name: triangle          # isosceles (here equilateral), both followers 1.0 m from the leader
      shape:
        - {robot: 1, x_m: 0.0,    y_m: 0.0}
        - {robot: 2, x_m: -0.866, y_m: 0.5}
        - {robot: 3, x_m: -0.866, y_m: -0.5}
      edges:
        - {from: 1, to: 2, controller: SBC}
        - {from: 1, to: 3, controller: SSC}
        - {from: 2, to: 3, controller: SSC}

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
  mode: path
  segments:
    - {type: line, length_m: 1.5, speed_mps: 0.3}
    - {type: circle, radius_m: 2.5, speed_mps: 0.3, duration_s: 34}

estimators:
  controller_input: team_localizer

sensing:
  pixel_noise: 2.0
  brightness_variation: 0.05
  corruption_fraction: 0.175  # paper: 15-20 % of frames

report:
  settle_s: 5
