workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: probes/paper_probe.yaml
scan:
  pattern: adaptive
  region: { min: [-28, -3], max: [-12, 3] }
  standoff: 150
  speed: 10
  transit_speed: 150
  frame_rate: 25
adaptive:
  standoffs: [150]
  stage1_direction: scan
coverage:
  tolerance_mm: 0.6
