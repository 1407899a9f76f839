# The step block (examples/step_block.yaml) on the small probe, two passes of 3 frames, seen through the default sensor model.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: small_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -2], max: [60, 2] }
  standoff: 150
  speed: 50
  frame_rate: 25
  acceleration: 0         # constant speed (no ramps): exactly three frames per pass
  pass_overlap: 0.2
sensor: { preset: industrial_cmos }
