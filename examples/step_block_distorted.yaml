# examples/step_block.yaml with the distorted probe (probes/paper_probe_distorted.yaml: k1 -0.12,
# k2 0.1, p1 4e-4, p2 -3e-4; 3.8 px at the sensor's corners), rendered through POV-Ray's mesh_camera
# (docs/lens_distortion.md). Calibrating it (examples/calibrate_distorted.yaml) measures k1 against a
# non-zero truth.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }    # the base plate; its top is the floor
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }   # the high side; a 40 mm wall at x = -20
probe: probes/paper_probe_distorted.yaml
robot:                    # an Adept Viper s650 beside the part; every frame is checked before rendering
  model: viper_s650
  pose: { xyz: [-420, 0, 0], ypr: [0, 0, 0] }
scan:
  pattern: raster
  region: { min: [-30, -40], max: [60, 40] }
  standoff: 150           # mm from the laser origin to the highest point of the region
  speed: 50               # mm/s along a pass
  transit_speed: 150      # mm/s between passes
  frame_rate: 100         # laser frames per second: 0.5 mm between profiles
  pass_overlap: 0.2       # fraction of the line width shared by neighbouring passes
  pass_direction: y
extractor:
  method: gaussian
