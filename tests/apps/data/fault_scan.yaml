# The step block on the small probe: two passes of 20 frames, 80 images of 96 x 128, for the fault
# tests (tests/apps/faults_test.sh): long enough to be interrupted mid-way, quick to render.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: ../../pipeline/data/small_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -20], max: [60, 20] }
  standoff: 150
  speed: 50
  frame_rate: 25
  acceleration: 0
  pass_overlap: 0.2
render:
  timeout_s: 5            # a povray that writes no image for 5 s is taken for hung
