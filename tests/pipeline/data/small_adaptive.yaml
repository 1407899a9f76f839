# The step block on the small probe, scanned adaptively over a 6 mm strip: the end-to-end test of
# both stages. The 96-column sensor samples the line every ~0.6 mm, hence the coarser coverage
# tolerance; stage 2 keeps the scan's standoff so that the line's sampling does not vary.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: small_probe.yaml
scan:
  pattern: adaptive
  region: { min: [-30, -3], max: [60, 3] }
  standoff: 150
  speed: 10
  transit_speed: 150
  frame_rate: 25          # 0.4 mm between stage-2 profiles
adaptive:
  standoffs: [150]
  stage1_direction: scan  # passes along y, stepping across the wall by the next-pass rule
coverage:
  tolerance_mm: 0.6
