# povscan calibrate examples/calibrate_dense.yaml -o out/calib_dense
# examples/calibrate.yaml with more and steeper views: 39 poses per target (tilts of 15 and 30 deg
# in six directions, against 20 deg in four), of which 25 show the whole chessboard to both
# cameras. Its estimate reconstructs the step block to 0.53 um, and the laser plane in camera 0's
# frame meets #13's 5 um (0.37 um), though not robustly: with rolls of 10 deg it was 17.4 um
# (docs/calibration.md, "A denser view set"). The rest as calibrate.yaml; 3 x its render time.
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
  tilts_deg: [0, 15, 30]        # the probe's axis from the target's normal
  azimuths: 6                   # tilt directions per non-zero tilt
  roll_deg: 15                  # turns about the probe's axis, alternately + and -
laser_plane: { inlier_mm: 0.05, iterations: 500 }
flood_irradiance: 0.9           # the flood light's image value on a white normal face
render: { supersample: 3 }      # the calibration images: 3 x 3 samples per pixel (corner accuracy)
