%YAML:1.0
---
# Das et al. 2002, §IV and §VI-A (Figs. 11-12): three Clodbuster trucks, leader
# R1 on a sinusoid, R2 and R3 in an isosceles triangle 1.0 m behind it (SB12C
# for R2, S13S23C for R3), one box obstacle in R3's path: R3 avoids it by
# switching modes (SDoC and back) while the team keeps the triangle. The
# in-line convoy is configured but not switched to (the §VI-B.3 passage
# behaviour: set formations.on_obstacle: in_line). Keys: configs/README.md.
name: paper_switching

run:
  duration_s: 54               # the leader's reference ends at 54.3 s (Figs. 11-12 end with it)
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
  mode: path
  segments:
    - {type: line, length_m: 1.5, speed_mps: 0.3}
    - {type: sinusoid, amplitude_m: 0.5, wavelength_m: 6.0, length_m: 12.0, speed_mps: 0.3}
    - {type: line, length_m: 2.0, speed_mps: 0.3}

obstacles:
  # On R3's path (R1's sinusoid is entered tangent to its heading, so its
  # axis runs 27.6° below it: R3 passes here at t = 25-34 s).
  - {type: box, x_m: 6.6, y_m: -3.75, theta_deg: 0, length_m: 0.5, width_m: 0.5, height_m: 0.3}

sensing:
  pixel_noise: 2.0
  brightness_variation: 0.05
  corruption_fraction: 0.175  # paper: 15-20 % of frames

report:
  settle_s: 5
