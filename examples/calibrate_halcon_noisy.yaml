# povscan calibrate examples/calibrate_halcon_noisy.yaml -o out/calib_halcon_noisy
# examples/calibrate_halcon.yaml with its scan through the industrial_cmos sensor model
# (docs/calibration.md, "Measured on 2026-12-23").
scene: step_block.yaml          # the scanner: probe, robot, sensor, render settings
method: sheet_of_light          # chessboard | sheet_of_light | both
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
  start: design                 # the probe's design values, perturbed as below
  # What the start is off by. Its basin, measured on this scan: 0.25 deg / 0.25 mm per camera
  # converges, 0.5 deg / 0.5 mm loses camera 1's samples (docs/calibration.md). focal_pct puts
  # the intrinsics off too; they are held there, so their error goes into the poses.
  perturbation: { rotation_deg: 0.25, translation_mm: 0.25, plane_deg: 0.15, plane_mm: 0.15,
                  focal_pct: 0.0 }
  # The outlier gate halves each round from start_outlier_mm to outlier_mm: 0.05 mm leaves out the
  # extractor's false detections at the solids' edges (about 3.5 x the RMS of 0.05 px of noise).
  estimation: { intrinsics: fixed, outlier_mm: 0.05, start_outlier_mm: 2.0, edge_mm: 0.3,
                rounds: 12 }
sensor: { preset: industrial_cmos }   # the scan through the sensor model
