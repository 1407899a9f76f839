# povscan calibrate examples/calibrate_distorted.yaml -o out/calib_distorted
# examples/calibrate.yaml for the distorted probe (examples/step_block_distorted.yaml): the lens
# distortion is estimated against a non-zero truth (k1 -0.12; docs/calibration.md).
scene: step_block_distorted.yaml # the scanner: probe, robot, sensor, render settings
targets:
  # The main target: every estimate comes from it. 11 x 8 inner corners of 4 mm (cols + rows odd
  # so that a half turn cannot be mistaken for the board).
  - { pattern: chessboard, cols: 11, rows: 8, pitch_mm: 4, pose: { xyz: [-20, -14, 0] } }
views:                          # probe poses per target, all checked for reach and collisions
  standoff_mm: 155              # laser origin to the target's centre
  depths_mm: [-25, 0, 25]       # added to the standoff
  tilts_deg: [0, 20]            # the probe's axis from the target's normal
  azimuths: 4                   # tilt directions per non-zero tilt
  roll_deg: 15                  # turns about the probe's axis, alternately + and -
laser_plane: { inlier_mm: 0.05, iterations: 500 }
# Intrinsics refined with the robot's poses, k3 held at 0: over this narrow field calibrateCamera
# with k3 free trades it against k1 and k2 (k3 = 0.55 against the truth 0 at these settings, 8.7
# at 1 x 1 samples with k1 11 % off; docs/calibration.md).
bundle: { refine_intrinsics: true }
flood_irradiance: 0.9           # the flood light's image value on a white normal face
# 2 x 2 samples per pixel: the mesh camera's lens include holds one face per sample (1.2 M faces,
# 166 MB a camera, parsed by every render; at 3 x 3 it is 375 MB and a render's parse outlasts a
# loaded machine's timeouts). 333 s with -j 2 (docs/calibration.md).
render: { supersample: 2, timeout_s: 900 }
