# The step block on the small probe (tests/pipeline/data/small_probe.yaml) for the browser tests:
# two passes of 20 frames along y, 0.5 mm apart, over the wall, so that the page sees the cloud grow for a few
# seconds and every panel (images with stripes, path, coverage) has something to show.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: ../../pipeline/data/small_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -5], max: [60, 5] }
  standoff: 150
  speed: 25
  frame_rate: 50
  acceleration: 0
  pass_overlap: 0.2
