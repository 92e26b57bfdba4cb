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
