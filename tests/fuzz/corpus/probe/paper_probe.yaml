# The default probe, built to the figures of Borangiu, Dogar & Dumitrache (IFAC 2008), section 1:
# measuring range 71-242 mm, scan line 31 mm wide at 71 mm and 83 mm wide at 242 mm, 480 samples
# along the line. The two cameras are placed by core/probe.h DesignProbe (docs/probe_design.md):
# the range fills the 640 sensor rows and the widths fill the 480 columns.
design:
  near_mm: 71
  far_mm: 242
  width_near_mm: 31
  width_far_mm: 83
  line_samples: 480       # sensor columns, along the laser line
  depth_pixels: 640       # sensor rows, across it
laser:
  fan_half_angle_deg: 15  # wider than the cameras' view, so the cameras bound the line
  stripe_sigma_mm: 0.2    # Gaussian sigma of the sheet's thickness
  peak_irradiance: 0.7    # image value on a normal white surface at reference_distance_mm
  reference_distance_mm: 150
timing:                   # 640 rows -> 50 fps; 128 rows -> 150 fps
  fixed_ms: 3.3333
  per_row_us: 26.0417
  max_fps: 150
tool:                     # the probe on the robot flange: laser origin O 100 mm out along the flange axis
  xyz: [0, 0, 100]
  ypr: [0, 0, 0]
