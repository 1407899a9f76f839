# The step block's wall on the small probe over a 16 x 6 mm patch across it, for a quick
# `povscan compare-strategies` in CI (tests/apps/cli_test.sh); see small_adaptive.yaml.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: small_probe.yaml
scan:
  pattern: adaptive
  region: { min: [-28, -3], max: [-12, 3] }
  standoff: 150
  speed: 10
  transit_speed: 150
  frame_rate: 25          # 0.4 mm between stage-2 profiles
adaptive:
  standoffs: [150]
  stage1_direction: scan  # passes along y, stepping across the wall by the next-pass rule
coverage:
  tolerance_mm: 0.6
