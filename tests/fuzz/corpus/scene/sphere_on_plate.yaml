workpiece:
  albedo: 0.7
  parts:
    - box: { min: [-50, -50, 0], max: [50, 50, 8] }
    - sphere: { center: [0, 0, 8], radius: 25 }
probe: probes/paper_probe.yaml
scan:
  pattern: spiral
  region: { min: [-40, -40], max: [40, 40] }
  standoff: 140
  speed: 50
  frame_rate: 100
  pass_overlap: 0.3
extractor:
  method: gaussian
