# povscan calibrate examples/calibrate_both.yaml -o out/calib_both
# examples/calibrate.yaml's views with both methods: the chessboard, then the HALCON-style one-scan
# method started from the chessboard's estimate (docs/calibration.md, "Measured on 2026-12-23").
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
method: both
sheet_of_light:
  target:                       # on a fixture at a known place in the world (mm)
    plate_width_mm: 48          # across the scan: fits the 55 mm laser line at 150 mm
    plate_length_mm: 70
    plate_thickness_mm: 5
    ramp_length_mm: 24          # rises across the line from 2 to 14 mm
    ramp_low_mm: 2
    ramp_high_mm: 14
    pyramid_base_mm: 26         # truncated pyramid: 26 mm square base, 10 mm top, 12 mm high
    pyramid_top_mm: 10
    pyramid_height_mm: 12
    margin_mm: 4
    pose: { xyz: [20, 0, 0] }
  standoff_mm: 150              # laser origin above the target's highest point
  profile_step_mm: 0.5          # travel between laser frames
  column_step: 2                # every 2nd sensor column's stripe sample
  start: chessboard             # the chessboard's estimate
  # The outlier gate halves each round from start_outlier_mm to outlier_mm: 0.05 mm leaves out the
  # extractor's false detections at the solids' edges (about 3.5 x the RMS of 0.05 px of noise).
  estimation: { intrinsics: fixed, outlier_mm: 0.05, start_outlier_mm: 2.0, edge_mm: 0.3,
                rounds: 12 }
