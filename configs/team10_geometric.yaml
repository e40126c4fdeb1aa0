%YAML:1.0
---
# Ten trucks with geometric sensing (docs/DESIGN.md "Geometric sensing": the
# simulator computes every robot's detections and obstacle reading from the
# truth; no frame is rendered or sent). The team is the paper's triangle
# (§VI-B.2: R2 1.0 m from R1 by SB12C, R3 by S13S23C) grown into a
# triangular lattice of four rows, 1.0 m between neighbours: every robot of
# rows 2 and 3 holds its place to its two neighbours ahead, or to the one
# ahead and the one beside it nearer the middle, by SS_ijC (eqs. 20-21). R1
# drives a line, a 25° left arc of radius 10 m and a line, still moving at
# the end. A box lies 1.5 m right of R10's way: R3, R6, R8 and R10 read it
# (R10 nearest, 1.16 m at seed 1), within the obstacle reading's reach
# (2.5 m) and outside δ_safe (0.8 m), so no one leaves the lattice for it.
# Seeds 1-6: success, no contact. The multi-process test
# (tests/tools/multiprocess_scale_test.cc) runs it as eleven processes.
# Eight colours for ten robots: five single collars, then five two-band
# collars of the other three colours. Keys: configs/README.md.
name: team10_geometric

run:
  duration_s: 30
  seed: 1
  control_period_s: 0.05
  physics_step_s: 0.002
  time_mode: lockstep
  lockstep_deadline_s: 1.0

robots:
  # Row 0: R1; row 1: R2 (left), R3; row 2: R5 (left), R4, R6; row 3: R9 (left), R7, R8, R10.
  - {id: 1,  color: red,    start: {x_m: 0.0,    y_m: 0.0,  theta_deg: 0}}
  - {id: 2,  color: green,  start: {x_m: -0.866, y_m: 0.5,  theta_deg: 0}}
  - {id: 3,  color: blue,   start: {x_m: -0.866, y_m: -0.5, theta_deg: 0}}
  - {id: 4,  color: yellow, start: {x_m: -1.732, y_m: 0.0,  theta_deg: 0}}
  - {id: 5,  color: violet, start: {x_m: -1.732, y_m: 1.0,  theta_deg: 0}}
  - {id: 6,  collar_bands: [orange, teal],  start: {x_m: -1.732, y_m: -1.0, theta_deg: 0}}
  - {id: 7,  collar_bands: [teal, orange],  start: {x_m: -2.598, y_m: 0.5,  theta_deg: 0}}
  - {id: 8,  collar_bands: [orange, azure], start: {x_m: -2.598, y_m: -0.5, theta_deg: 0}}
  - {id: 9,  collar_bands: [azure, orange], start: {x_m: -2.598, y_m: 1.5,  theta_deg: 0}}
  - {id: 10, collar_bands: [teal, azure],   start: {x_m: -2.598, y_m: -1.5, theta_deg: 0}}

formations:
  initial: lattice
  shapes:
    - name: lattice
      shape:
        - {robot: 1,  x_m: 0.0,    y_m: 0.0}
        - {robot: 2,  x_m: -0.866, y_m: 0.5}
        - {robot: 3,  x_m: -0.866, y_m: -0.5}
        - {robot: 4,  x_m: -1.732, y_m: 0.0}
        - {robot: 5,  x_m: -1.732, y_m: 1.0}
        - {robot: 6,  x_m: -1.732, y_m: -1.0}
        - {robot: 7,  x_m: -2.598, y_m: 0.5}
        - {robot: 8,  x_m: -2.598, y_m: -0.5}
        - {robot: 9,  x_m: -2.598, y_m: 1.5}
        - {robot: 10, x_m: -2.598, y_m: -1.5}
      edges:
        - {from: 1, to: 2,  controller: SBC}
        - {from: 1, to: 3,  controller: SSC}
        - {from: 2, to: 3,  controller: SSC}
        - {from: 2, to: 4,  controller: SSC}
        - {from: 3, to: 4,  controller: SSC}
        - {from: 2, to: 5,  controller: SSC}
        - {from: 4, to: 5,  controller: SSC}
        - {from: 3, to: 6,  controller: SSC}
        - {from: 4, to: 6,  controller: SSC}
        - {from: 4, to: 7,  controller: SSC}
        - {from: 5, to: 7,  controller: SSC}
        - {from: 4, to: 8,  controller: SSC}
        - {from: 6, to: 8,  controller: SSC}
        - {from: 5, to: 9,  controller: SSC}
        - {from: 7, to: 9,  controller: SSC}
        - {from: 6, to: 10, controller: SSC}
        - {from: 8, to: 10, controller: SSC}

gains:
  k1: 1.0
  k2: 1.0
  ko: 1.0
  d_m: 0.1

leader:
  mode: path
  segments:
    - {type: line, length_m: 2.0, speed_mps: 0.3}
    - {type: arc, radius_m: 10.0, angle_deg: 25, speed_mps: 0.3}
    - {type: line, length_m: 4.0, speed_mps: 0.3}

obstacles:
  - {type: box, x_m: 4.0, y_m: -3.0, theta_deg: 0, length_m: 0.5, width_m: 0.5, height_m: 0.3}

sensing:
  mode: geometric
  corruption_fraction: 0.175  # paper: 15-20 % of frames (geometric: frames lost)

report:
  settle_s: 5
