workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -45, 0], max: [60, 45, 10] }
    - box: { min: [-60, -45, 10], max: [-25, 45, 35] }
    - box: { min: [25, -45, 10], max: [60, 45, 35] }
    - box: { min: [-25, -45, 10], max: [25, -20, 35] }
    - box: { min: [-25, 20, 10], max: [25, 45, 35] }
table:
  center: [0, 0]
  top: 0
  radius: 110
  thickness: 30
  speed: 60
probe: probes/paper_probe.yaml
robot:
  model: viper_s650
  pose: { xyz: [-430, 0, -30], ypr: [0, 0, 0] }
scan:
  pattern: raster
  region: { min: [-55, -55], max: [55, 55] }
  standoff: 140
  speed: 50
  frame_rate: 10
  pass_overlap: 0.2
  pass_direction: y
  table_angles: [0, 90]
overview:
  position: [400, -950, 840]
  look_at: [-170, 0, 290]
  fov_deg: 45
  width: 640
  height: 480
  every: 10
extractor:
  method: gaussian
