# The paper's platform with a per-leg jerk limit: paper-rig.yaml apart from these four lines and
# limits.jerk (keep the two equal otherwise). The daemon then runs the jerk-limited planner
# (docs/jerk.md) on moves, retargets and stops; a stream request of a mode the planner refuses under
# a jerk limit is answered with the reason (docs/daemon.md, "Jerk limit").
# The electric-cylinder Stewart platform of the paper (section 3.2): 6-6 hexapod, joints in pairs.
# Units: metres, seconds, degrees where the key says _deg.
geometry:
  base_radius: 1.1                    # joint circle radius of the base [m]
  platform_radius: 0.82               # joint circle radius of the platform [m]
  base_short_side_angle_deg: 15.7     # angle between the two joints of a base pair [deg]
  platform_short_side_angle_deg: 14.0 # angle between the two joints of a platform pair [deg]
  neutral_height: 1.58                # z of the platform centre at the neutral pose [m] (~mid-stroke)

limits:
  stroke_min: 1.425                   # shortest leg length [m] (joint centre to joint centre)
  stroke_max: 2.1                     # longest leg length [m]
  velocity: 0.2                       # |ldot| limit [m/s]
  acceleration: 0.6                   # |lddot| limit [m/s^2]
  jerk: 5.0                           # |ldddot| limit [m/s^3]
  # joint_angle_max_deg: 30         # optional: deflection from the neutral leg direction at either joint

# Workspace levels (paper section 2.4): reachable = some orientation of the range is feasible at a
# position, total-orientation = every orientation of the range is, rated = the region below (checked at
# start-up to lie inside total-orientation). The paper does not give its range; +-5 deg on all three
# angles leaves a usable total-orientation workspace on this rig (0.16 m^3, z 1.35..1.81 m).
workspace:
  orientation_range_deg: {roll: 5, pitch: 5, yaw: 5, samples: 5}   # +- about neutral; 5^3 samples
  grid: {x: [-1.01, 1.01], y: [-1.01, 1.01], z: [1.09, 2.01], resolution: 0.02}  # [m]; 101 x 101 x 46 cells,
                                      # centred on x = y = 0 and on z = 1.10, 1.12, ..., 2.00
  rated: {shape: cylinder, centre: [0, 0], radius: 0.2, z: [1.45, 1.65]}    # [m]
  # map_file: paper-rig.map          # optional: load the map written by `stewart-kin --write-map`

# Velocity bound scaling lambda_v (eqs 62-66), the paper's values. On this rig kappa stays within about
# 2.5..3.4 over the total-orientation workspace, so kappa0 = 10 / kappac = 20 never engage and only the
# region levels act; `stewart-kin --map-stats` prints the distribution and percentile-derived thresholds,
# which can be used instead with kappa0_percentile / kappac_percentile (e.g. 50 and 99).
regulation:
  enabled: true
  lambda_min: 0.8                     # eq 63, in the intermediate region
  lambda_out: 0.4                     # eq 64, in the outer region
  kappa0: 10                          # eq 63 normal threshold
  kappac: 20                          # eq 63 critical threshold

# Online planner (docs/planner.md). All keys optional; these are the defaults.
planner:
  ts: 0.002                 # sampling period [s]
  velocity_scaling: paper   # paper: lambda_v of eqs 62-66 | none: lambda_v = 1
  braking_margin: 0.85      # fraction of |a-| the filter and the braking profile plan with
  stream_delay: 0.2         # stream playback delay [s]; full leg speed needs about v / (2 a) = 0.17 s
  stroke_margin: 0.001      # targets keep this far from both stroke ends [m]
  path_check_samples: 64    # points at which a new path is checked against the stroke
  violation_tolerance: 1.0e-6  # leg acceleration counts as a violation above limit * (1 + this)
