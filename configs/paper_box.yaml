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
#   error through which the P-law of eqs. 15-16 pushes (k1 · 3.8 cm/s over
#   the leader's pace: about 0.75 N a follower through the drive, whose
#   force is m/τ = 20 N/(m/s) times the speed error): the box's friction,
#   1.5 N, and no more.
#
# The squeeze (squeeze_n below; controllers/grasp_pressure.h): with the
# shape alone R1 is touched with about 0 N on the straights — its force is
# (40 N/m · e − 1.5 N) / 3 for the laws' error e, whatever R1 commands, the
# followers feeding its command forward — and its contact came and went
# (seeds 42000-42019: contact with all three 0.81 median; on seeds 40000,
# 42000, 44000 R1 touched 0.80-0.81 of the time, R2 and R3 0.99-1.00: the
# box's front face 2.0 cm from R1's core, the edge of Box2D's touching
# distance, its two 1 cm skins; R1's drive 0.01 N). A deeper shape presses
# harder but pushes R1 faster than g(t), whose open-loop arc (ω = κ v)
# then turns too far (x = -0.86: 0.96, box path 0.24 m, R1 at 0.227 m/s).
# So the squeeze is explicit: 0.5 N on R1, a third of the box's friction
# (the drives' forces vary by 0.03 N on the straights, but R3's falls from
# +1.05 to -0.28 N at the arc's start, below), R1 holding back by
# 0.5 N / 20 N/(m/s) = 0.025 m/s so that it keeps g(t)'s pace and
# curvature, R2 and R3 pushing 0.0125 m/s each beyond their laws, and every
# follower feeding forward its leader's pace (the leader's command less its
# offset), not the command (measured, seeds 50000-50009: 0.5 N contact 0.98,
# box path 0.07 m; 1.0 N 0.996 but 0.10 m, the box turned on the arc takes
# less of the squeeze than R1 holds back for, and R1, slower than g(t),
# turns less). R2 ends
# about 4.6 % off l12^d, holding the box against R1: the verdict reads that
# as the grasp (report/run_metrics.h, a follower that carries an object),
# not as a separation error. What is left: the arc's start (15 s), where
# the followers' places swing outwards as R1 turns, a kink in their paths
# that the car-like trucks round off: about 0.5 s without R1 or R3.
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
     friction: 0.3, carried: true, grasp_margin_m: 0.1, squeeze_n: 0.5}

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
