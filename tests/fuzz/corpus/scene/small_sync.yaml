workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: probes/paper_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -20], max: [60, 20] }
  standoff: 150
  speed: 50
  frame_rate: 100
sync:
  controller: { mode: interrupt }
  interpolation: { max_gap_s: 0.05 }
