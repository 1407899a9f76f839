workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: probes/paper_probe.yaml
robot:
  model: viper_s650
  pose: { xyz: [-420, 0, 0], ypr: [0, 0, 0] }
scan:
  pattern: raster
  region: { min: [-30, -40], max: [60, 40] }
  standoff: 150
  speed: 50
  transit_speed: 150
  frame_rate: 100
  pass_overlap: 0.2
  pass_direction: y
extractor:
  method: gaussian
