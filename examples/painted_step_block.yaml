# examples/step_block.yaml painted in a checker (docs/materials.md, "Albedo textures"): the albedo
# steps between 0.2 and 0.8 on 3 mm cubes fixed to the part, so the laser line crosses an albedo
# edge every 3 mm. The geometry and its truth are the step block's; what changes is the stripe's
# brightness along and across it, and so the extractors' bias at the edges.
workpiece:
  material: { albedo: 0.5, texture: { pattern: checker, period_mm: 3, contrast: 0.6,
                                      origin: [0.4, 0.7, 0.3] } }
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
