# Parameters of the Vigil reference cell (every field: docs/params.md).
# Units are in the key names. Unknown keys and out-of-range values are errors.

controller:
  cycle_ms: 16                      # major cycle of the controller (paper: 16 ms)
  # Joint limits at 100 % (J1..J6, then the rotary table). Never above the URDF limits.
  joint_speed_max_deg_s: [328, 300, 375, 375, 375, 600, 90]
  joint_accel_max_deg_s2: [1200, 1100, 1400, 1800, 1800, 2400, 180]
  linear_speed_max_mm_s: 1000       # straight-line (MOVES) speed at SPEED 100
  linear_accel_max_mm_s2: 4000
  angular_speed_max_deg_s: 180      # tool rotation speed of straight-line moves at SPEED 100
  angular_accel_max_deg_s2: 720
  ik_max_joint_step_deg: 11.5       # a per-cycle IK change larger than this is a jump: stop
  jog_tool_speed_cap_mm_s: 250      # ISO 10218-1 reduced speed in MANUAL
  jog_angular_speed_max_deg_s: 28.6 # World/Tool rotation jog at pendant 100 %
  jog_joint_speed_pct: 25           # joint jog at pendant 100 %, % of the joint speed limit
  jog_accel_pct: 50
  monitor_speed_slew_pct_s: 100     # monitor speed changes by at most 100 %/s
  estop_decel_pct: 100              # stop category 1: decelerate at the full limits
  standstill_deg_s: 0.0057
  servo_bandwidth_hz: 0             # 0: measured joints = command one cycle later
  # initial_joints_deg: absent -> the SRDF "home" pose (table at 0)

heartbeat:
  enabled: true
  period_ms: 32                     # the watchdog's heartbeat period (paper: 32 ms)
  late_ms: 100                      # slow-down starts past this age
  lost_ms: 300                      # speed target 0 (controlled stop) past this age
  ramp_down_per_s: 4                # heartbeat scale falls at most 4/s
  ramp_up_per_s: 1                  # and rises at most 1/s once heartbeats are back
  curve_exponent: 1                 # shape of the target between late and lost
  recover_ok_cycles: 3              # on-time cycles after a loss before motion may resume
  echo_late_ms: 400                 # same curve on the age of the newest state the watchdog echoed
  echo_lost_ms: 600                 #   (docs/firmware.md, "Echo age")

noise:
  enabled: false                    # vibration on the measured joints (paper, section III.A)
  seed: 1
  amplitude_deg: 0.005
  frequency_hz: 12

# The controller's own check: the tool point against at most 4 obstacles, set here only.
native_obstacles:
  - name: cnc_envelope              # CNC bed, column and spindle with a 20 mm margin
    kind: box
    center_mm: [150, 875, 260]
    size_mm: [840, 590, 1720]
  - name: rotary_table_envelope     # rotary base and table plate (not the part), 20 mm margin
    kind: cylinder
    center_mm: [420, 0, -600]       # base centre on the floor
    radius_mm: 190
    height_mm: 840                  # up to z = 240 mm (plate top is 220 mm)
  - name: work_table_envelope
    kind: box
    center_mm: [150, -850, -215]
    size_mm: [740, 540, 770]        # floor to 20 mm above the top (z = 170 mm)

link:
  publish_every_cycles: 2           # state every 2 cycles = 32 ms, as in the paper

# watchdog: and planner: sections belong to vigil-watchdog and vigil-plan.

# The predictive watchdog (docs/watchdog.md). Distances in mm, times in ms.
watchdog:
  d_low_mm: 5                       # default for every pair: never closer than this
  d_high_mm: 25                     # default: fully clear above this (eq. 5)
  gamma_c: 1.0                      # eq. 5 exponent
  pairs:                            # per link pair (either order), paper's example values
    - {a: probe, b: table_top, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: part, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: rotary_base, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: cnc, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: work_table, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: link4, d_low_mm: 3, d_high_mm: 10}   # 10 mm apart by design
    - {a: link2, b: link4, d_low_mm: 3, d_high_mm: 10}   # the folded elbow is close by design
  stop_margin_mm: 5                 # kept before d_low on top of the stopping distance
  brake_factor: 0.8                 # assume 80 % of the controller's stop deceleration
  slow_decel_factor: 0.5            # speed law brakes at half the achievable path decel
  path_step_ms: 32                  # predicted pose spacing before swept refinement
  frozen_after_ms: 146              # no new state this long: frozen-controller alarm (3 periods + 50)
  horizon:
    default_rtt_ms: 50              # until the link has measured a round trip
    period_ms: 32                   # state / heartbeat period
    margin_ms: 30
    warn_lookahead_ms: 500          # warnings look this far beyond the stopping horizon
    retry_periods: 1                # a lost e-stop request is re-sent one period later
  swept:
    max_depth: 6
    max_queries: 96                 # per sample; an unproven segment stops like a violation (own cause)
  decision:
    closer_epsilon_mm: 1
    beep_hold_ms: 400
    beep_leave_band_mm: 3
    speed_hold_ms: 500
    speed_release_pct_s: 50
    speed_min_step_pct: 2
  jog:
    window: 12                      # samples (x 32 ms) in the eq. 1 / eq. 2 fit
    min_samples: 5
    speed_window: 6
    huber_mm: 0.4
    rotation_length_mm: 100
    table_length_mm: 300
    standstill_travel_mm: 1.5
    standstill_speed_mm_s: 5
    cartesian_bias: 1.15

# Scan planner (vigil-plan, docs/planner.md): pattern, map, Ray Shooting, constraints.
planner:
  pattern: cylindrical              # grid | cylindrical | spherical
  part_link: part                   # link of the scanned part (turns with the table)
  part_radius_m: 0.085              # circumscribed cylinder of the 120 mm cube
  part_height_m: 0.12
  grid_size_m: [0.12, 0.12]         # grid pattern: raster extent
  passes: 3                         # rings (cylindrical, spherical) or rows (grid)
  standoff_m: 0.01                  # TCP (the probe's measuring point) off the surface
  ring_z_m: [0.055, 0.105]          # cylindrical: first and last ring height in the part frame
  elevation_deg: [10, 50]           # spherical: lowest and highest ring
  tool_roll_deg: 0
  speed_m_s: 0.05                   # probe speed relative to the part
  dt_s: 0.2                         # time step of the map and of the program
  theta_rows: 180                   # map rows over one table revolution (2 deg)
  substeps: 2                       # table positions per row (1 deg)
  # table_speed_max_deg_s / table_accel_max_deg_s2: absent -> the controller's table limits
  k_a: 1.0                          # cost weight of the table acceleration (rad/s^2)^2
  k_omega: 1.0                      # cost weight of the table speed (rad/s)^2
  k_f: 10.0                         # cost weight of (1 - f)
  horizon_steps: 12                 # ray look-ahead
  start_stride: 1                   # try every row of the first column as the start
  run_dp: true                      # exact optimum for the cost gap
  joint_gamma: [0.5, 0.5, 0.5, 0.5, 0.5, 0.2]   # eq. 4 exponents (J6 has two turns)
  collision_gamma: 1.0              # eq. 5 exponent
  pair_combine: product             # product | min of the per-pair factors
  singularity:                      # eq. 5-style ramps on the singularity distances
    shoulder_m: [0.03, 0.12]        # wrist centre from the J1 axis
    elbow_sin: [0.05, 0.30]         # |sin| upper arm / forearm
    wrist_sin: [0.09, 0.35]         # |sin| J4 / J6 axes
    gamma: 1.0
  d_low_mm: 5                       # every pair not listed (same values as the watchdog)
  d_high_mm: 25
  pairs:
    - {a: probe, b: table_top, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: part, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: rotary_base, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: cnc, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: work_table, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: link4, d_low_mm: 3, d_high_mm: 10}
    - {a: link2, b: link4, d_low_mm: 3, d_high_mm: 10}
