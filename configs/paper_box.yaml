%YAML:1.0
---
# §VI-B.4, Fig. 21: distributed manipulation. The team starts centred
# around a movable box, "trapping" it in its midst, and flows along the
# leader's trajectory; a constraining formation geometry keeps the box in
# contact with all three trucks. The dilation controller SB12B123 (eqs.
# 15-16) holds the shape, i.e. the grasp, and leaves only the scale ρ to the
# one range estimate (Remark 4); R3 is placed by two bearings.
#
# The grasp (formation frame = R1's body frame, x forward, y left):
#   R1 ahead of the box, its rear bumper on the box's front face; R2 and R3
#   behind it, side by side 0.44 m apart (0.14 m between their sides), each
#   front bumper on half of the box's rear face (0.23 m of its 0.30 m
#   width overlaps the 0.6 m wide box). The box (0.4 m long) fills
#   x in [-0.25, -0.65]; the followers' centres are 0.25 m behind it.
#   Nominal contact: followers at x = -0.90. The simulator's contacts keep
#   the polygons' skins apart (Box2D's polygon radius, about 1 cm a shape):
#   measured with the trucks pressing, the follower's reference point sits
#   at l12 = 0.864-0.872 m, not the nominal 0.830 m. The shape puts the
#   followers at the nominal contact, x = -0.90 (l12^d = hypot(0.80, 0.22)
#   = 0.830 m): 3.8 cm inside the contact geometry measured, the steady
#   error through which the P-law of eqs. 15-16 squeezes (k1 · 3.8 cm/s over
#   the leader's speed: about 0.75 N a follower through the drive, half the
#   box's friction each). The followers' observers measure the leader's
#   velocity from its commands (below), so that steady error does not wind
#   up the feed-forward. Deeper inside grips better but shoves the leader
#   (measured, seeds 3000-3002: x = -0.88 contact 0.91, path 0.15 m, R2
#   7 % off its l12^d; x = -0.86 contact 0.96, path 0.24 m, 10 %).
#   That squeeze is all the box's friction and no more (2 × 20 N/(m/s) ×
#   3.8 cm = 1.52 N against 1.5 N; the drive's force is m/τ times the
#   speed error): R1 is touched with about 0 N on the straights, and its
#   contact comes and goes there. Pushing R1 too leaves the followers less
#   (their feed-forward is R1's command, which the push outruns): R1's
#   force is (40 N/m · e − 1.5 N) / 3 for a squeeze e, 0.5 N at e = 7.5 cm.
#   R2 ends 4.6-5.1 % off l12^d, holding the box against R1: the verdict
#   reads that as the grasp (report/run_metrics.h, a follower that carries
#   an object), not as a separation error.
#
# The box: 0.4 m × 0.6 m, 0.12 m high — lower than the collars' bands
# (0.15-0.25 m), so that it never hides a teammate's collar from a camera at
# 0.40 m (every line of sight to a band passes above 0.15 m) — 0.5 kg (a
# cardboard box with some load for 1/10-scale trucks), μ = 0.3 on the floor:
# 1.5 N of friction, half a truck's drive force (m a_max = 3 N). Declared
# `carried`: each robot knows where it holds it in its own frame (its grasp
# region, the box's start footprint grown by 0.1 m), so its obstacle detector
# does not take it for an obstacle (no SDoC, no CollisionRecovery), and
# touching it is no collision in the verdict.
name: paper_box

run:
  duration_s: 40              # the run ends on the last line, before g(t) does (45.5 s)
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
collar:
  radius_m: 0.10
  height_m: 0.20

robots:                        # the grasp above, each 1-2 cm clear of the box
  - {id: 1, color: red,   start: {x_m: 0.0,   y_m: 0.0,   theta_deg: 0}}
  - {id: 2, color: green, start: {x_m: -0.92, y_m: 0.22,  theta_deg: 0}}
  - {id: 3, color: blue,  start: {x_m: -0.92, y_m: -0.22, theta_deg: 0}}

colors:
  - {name: red,   y: [40, 220], u: [108, 148], v: [178, 218]}
  - {name: green, y: [40, 220], u: [59, 99],   v: [59, 99]}
  - {name: blue,  y: [40, 220], u: [178, 218], v: [108, 148]}

formations:
  initial: grasp
  shapes:
    - name: grasp
      shape:
        - {robot: 1, x_m: 0.0,   y_m: 0.0}
        - {robot: 2, x_m: -0.90, y_m: 0.22}
        - {robot: 3, x_m: -0.90, y_m: -0.22}
      edges:                   # SB12B123: R2 by (ρ, ψ12), R3 by ψ13 and ψ23
        - {from: 1, to: 2, controller: SBC}
        - {from: 1, to: 3, controller: DILATION}
        - {from: 2, to: 3, controller: DILATION}

gains:
  k1: 1.0
  k2: 1.0
  ko: 1.0
  d_m: 0.1

leader:
  mode: path
  segments:                    # 0.2 m/s: 3 m straight, a gentle 30° left arc of 4 m radius, straight on
    - {type: line, length_m: 3.0, speed_mps: 0.2}
    - {type: arc, radius_m: 4.0, angle_deg: 30, speed_mps: 0.2}
    - {type: line, length_m: 4.0, speed_mps: 0.2}

objects:
  - {x_m: -0.46, y_m: 0.0, theta_deg: 0, length_m: 0.4, width_m: 0.6, height_m: 0.12, mass_kg: 0.5,
     friction: 0.3, carried: true, grasp_margin_m: 0.1}

estimators:
  leader_observer:
    # Each leader's (v, ω) measured from its own commands (R<i>.CMD through
    # its truck model; estimators/leader_observer.h): without it a follower
    # held back by the box reads as a faster leader and the feed-forward of
    # eqs. 15-16 winds up. The followers' executed motion differs from what
    # their commands make of it by the box's contact forces (pushing it
    # costs a truck up to 0.1 m/s of its commanded speed): σ 0.1 m/s.
    use_leader_commands: true
    follower_speed_sigma_mps: 0.1

sensing:
  pixel_noise: 2.0
  brightness_variation: 0.05
  corruption_fraction: 0.175   # paper: 15-20 % of frames

report:
  settle_s: 5
