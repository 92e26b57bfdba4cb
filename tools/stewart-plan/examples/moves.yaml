# Two moves on the paper's rig: a 4 s cosine-law move (eq 67 stretched), then a retarget while moving
# (as fast as allowed), and a return home. Poses: [x, y, z, roll, pitch, yaw] in m and degrees.
moves:
  - {at: 0.0, pose: [0.15, -0.10, 1.65, 3, -2, 5], duration: 4.0}
  - {at: 2.0, pose: [-0.10, 0.15, 1.50, -2, 2, -4]}
  - {at: 6.0, pose: [0.0, 0.0, 1.58, 0, 0, 0]}
