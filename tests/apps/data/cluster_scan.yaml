# The step block on the small probe: two passes of 9 frames, 36 images of 96 x 128, for the
# cluster tests (scripts/cluster_test.sh): a 4-task Slurm array and GNU parallel over 4 shards.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }
probe: ../../pipeline/data/small_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -8], max: [60, 8] }
  standoff: 150
  speed: 50
  frame_rate: 25
  acceleration: 0
  pass_overlap: 0.2
