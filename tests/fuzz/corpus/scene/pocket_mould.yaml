workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -45, 0], max: [60, 45, 10] }
    - box: { min: [-60, -45, 10], max: [-25, 45, 35] }
    - box: { min: [25, -45, 10], max: [60, 45, 35] }
    - box: { min: [-25, -45, 10], max: [25, -20, 35] }
    - box: { min: [-25, 20, 10], max: [25, 45, 35] }
probe: probes/paper_probe.yaml
scan:
  pattern: raster
  region: { min: [-50, -35], max: [50, 35] }
  standoff: 140
  speed: 50
  transit_speed: 150
  frame_rate: 100
  pass_overlap: 0.2
  pass_direction: y
