# povscan calibrate examples/calibrate.yaml -o out/calib
# Calibrates the scanner of the step-block scene (the paper's probe on the Viper s650) from
# rendered images of two target plates on the floor, as a user calibrates the real one, and
# scores every estimate against the truth (docs/calibration.md).
scene: step_block.yaml          # the scanner: probe, robot, sensor, render settings
targets:
  # The main target: every estimate comes from it. 11 x 8 inner corners of 4 mm (cols + rows odd
  # so that a half turn cannot be mistaken for the board).
  - { pattern: chessboard, cols: 11, rows: 8, pitch_mm: 4, pose: { xyz: [-20, -14, 0] } }
  # A second target: its own intrinsics, to compare (a 9 x 7 grid of 2.5 mm discs, 5 mm apart).
  - { pattern: circle_grid, cols: 9, rows: 7, pitch_mm: 5, circle_diameter_mm: 2.5,
      pose: { xyz: [60, -15, 0] } }
views:                          # probe poses per target, all checked for reach and collisions
  standoff_mm: 155              # laser origin to the target's centre
  depths_mm: [-25, 0, 25]       # added to the standoff
  tilts_deg: [0, 20]            # the probe's axis from the target's normal
  azimuths: 4                   # tilt directions per non-zero tilt
  roll_deg: 15                  # turns about the probe's axis, alternately + and -
laser_plane: { inlier_mm: 0.05, iterations: 500 }
flood_irradiance: 0.9           # the flood light's image value on a white normal face
render: { supersample: 3 }      # the calibration images: 3 x 3 samples per pixel (corner accuracy)
