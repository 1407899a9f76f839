# The paper's Fig. 3 profile: a mould with one vertical wall. The laser line lies along x, across
# the wall; the two passes run along y. The wall faces -x at x = -20. Pass 0's laser origin is over
# the high side, so the wall throws a laser shadow on the floor just in front of it (about 3.5 mm
# wide), and pass 1 is too far away to see that floor: the strip is missing from the cloud, the
# occluded region for which the paper's adaptive strategy generates a supplementary pass.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -40, 0], max: [60, 40, 10] }    # the base plate; its top is the floor
    - box: { min: [-20, -40, 10], max: [60, 40, 50] }   # the high side; a 40 mm wall at x = -20
probe: probes/paper_probe.yaml
robot:                    # an Adept Viper s650 beside the part; every frame is checked before rendering
  model: viper_s650
  pose: { xyz: [-420, 0, 0], ypr: [0, 0, 0] }
scan:
  pattern: raster
  region: { min: [-30, -40], max: [60, 40] }
  standoff: 150           # mm from the laser origin to the highest point of the region
  speed: 50               # mm/s along a pass
  transit_speed: 150      # mm/s between passes
  frame_rate: 100         # laser frames per second: 0.5 mm between profiles
  pass_overlap: 0.2       # fraction of the line width shared by neighbouring passes
  pass_direction: y
extractor:
  method: gaussian
