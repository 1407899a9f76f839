workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -60, 0], max: [60, 60, 10] }
    - box: { min: [-20, -60, 10], max: [60, 60, 50] }
table: { center: [0, 0], top: 0, radius: 100, thickness: 20, speed: 90 }
probe: probes/paper_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -2], max: [60, 2] }
  standoff: 150
  speed: 50
  frame_rate: 25
  acceleration: 0
  table_angles: [0, 90]
