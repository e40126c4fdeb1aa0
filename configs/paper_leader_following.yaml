%YAML:1.0
---
# Das et al. 2002, §VI-B.2, Figs. 16-17: the leader drives a circle (0.4 m/s,
# radius 1.05 m); the follower keeps 0.6 m at a relative bearing of 180° with
# SB12C and the EKF's feed-forward; it is restrained for 5 s at t = 65 s.
# Keys: configs/README.md.
name: paper_leader_following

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

# k1 sets eq. 4's separation time constant 1/k1 (the paper gives no gains).
# The restraint leaves the follower 1.5 m beyond its 0.6 m with the leader
# 110 deg off its bearing; under the truck's limits (1 m/s, 1 m/s^2, 30 deg
# steering) the separation is back within 10 % after 4.9 s at k1 = 1 and
# 3.4 s at k1 = 2 with the paper's constant k2. k1 = 2 keeps 1/k1 = 0.5 s
# well above the truck's lag plus the frame period (0.15 + 0.05 s) and
# tracks the circle to 0.25 % instead of 1.5 % (sweep). The rejoin (the
# default gains.rejoin_fraction 0.4: separation first while it is more than
# 40 % off, at a closing speed the truck can stop from) brings the released
# follower back in 3.0 s instead of the paper's law's 3.55 s (the truck's
# floor, full speed straight at the leader, is 2.65 s; docs/DESIGN.md
# "Controllers").
gains: {k1: 2.0, k2: 1.0, ko: 1.0, d_m: 0.1}

leader:
  segments:
    - {type: circle, radius_m: 1.05, speed_mps: 0.4, duration_s: 90}

sensing:
  corruption_fraction: 0.175

faults:
  - {type: restrain, robot: 2, start_s: 65, end_s: 70}

report:
  settle_s: 5
