workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-80, -55, 0], max: [80, 55, 10] }
    - box: { min: [-80, -55, 10], max: [-62, 55, 45] }
    - box: { min: [62, -55, 10], max: [80, 55, 45] }
    - box: { min: [-62, -55, 10], max: [62, -42, 45] }
    - box: { min: [-62, 42, 10], max: [62, 55, 45] }
    - box: { min: [-14, -18, 10], max: [14, 18, 40] }
    - box: { min: [33, -28, 10], max: [37, 28, 35] }
probe: probes/paper_probe.yaml
robot:
  model: viper_s650
  pose: { xyz: [-470, 0, 0], ypr: [0, 0, 0] }
scan:
  pattern: raster
  region: { min: [-66, -46], max: [66, 46] }
  standoff: 140
  speed: 50
  transit_speed: 150
  frame_rate: 100
  pass_overlap: 0.2
  pass_direction: y
extractor:
  method: gaussian
