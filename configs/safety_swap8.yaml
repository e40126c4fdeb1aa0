%YAML:1.0
---
# Eight trucks that must cross: the leader R1 drives straight on at 0.2 m/s;
# six followers start on the wrong side of it — each at the mirror image
# (y → −y in R1's frame) of its place in the formation — and R8 rides ahead.
# SB_1jC (eqs. 2–3) turns each follower's bearing ψ_1j the short way round,
# so the pairs (R2, R3), (R4, R5), (R6, R7) meet head-on on R1's axis.
# Run it with the safety filter off (as here) and on (append the section
# below) to count the collisions it prevents:
#   safety: {enabled: true, min_distance_m: 0.6, gamma: 1.0}
# Keys: configs/README.md.
name: safety_swap8

run:
  duration_s: 25
  seed: 1
  control_period_s: 0.05
  physics_step_s: 0.002
  time_mode: lockstep
  lockstep_deadline_s: 1.0

robots:
  # R1 at the origin; the followers' places are the `column` shape below.
  - {id: 1, color: red,    start: {x_m: 0.0,  y_m: 0.0,  theta_deg: 0}}
  - {id: 2, color: green,  start: {x_m: -0.8, y_m: -0.9, theta_deg: 0}}
  - {id: 3, color: blue,   start: {x_m: -0.8, y_m: 0.9,  theta_deg: 0}}
  - {id: 4, color: yellow, start: {x_m: -1.6, y_m: -0.9, theta_deg: 0}}
  - {id: 5, color: violet, start: {x_m: -1.6, y_m: 0.9,  theta_deg: 0}}
  - {id: 6, color: orange, start: {x_m: -2.4, y_m: -0.9, theta_deg: 0}}
  - {id: 7, color: teal,   start: {x_m: -2.4, y_m: 0.9,  theta_deg: 0}}
  - {id: 8, color: azure,  start: {x_m: 1.0,  y_m: 0.0,  theta_deg: 0}}

formations:
  initial: column
  shapes:
    - name: column
      shape:
        - {robot: 1, x_m: 0.0,  y_m: 0.0}
        - {robot: 2, x_m: -0.8, y_m: 0.9}
        - {robot: 3, x_m: -0.8, y_m: -0.9}
        - {robot: 4, x_m: -1.6, y_m: 0.9}
        - {robot: 5, x_m: -1.6, y_m: -0.9}
        - {robot: 6, x_m: -2.4, y_m: 0.9}
        - {robot: 7, x_m: -2.4, y_m: -0.9}
        - {robot: 8, x_m: 1.0,  y_m: 0.0}
      edges:
        - {from: 1, to: 2, controller: SBC}
        - {from: 1, to: 3, controller: SBC}
        - {from: 1, to: 4, controller: SBC}
        - {from: 1, to: 5, controller: SBC}
        - {from: 1, to: 6, controller: SBC}
        - {from: 1, to: 7, controller: SBC}
        - {from: 1, to: 8, controller: SBC}

gains:
  k1: 1.0
  k2: 1.0
  ko: 1.0
  d_m: 0.1

leader:
  mode: path
  segments:
    - {type: line, length_m: 5.0, speed_mps: 0.2}

sensing:
  pixel_noise: 2.0
  brightness_variation: 0.05
  corruption_fraction: 0.175  # paper: 15-20 % of frames

report:
  settle_s: 5
