# examples/step_block.yaml in aluminium (docs/materials.md): a diffuse term and a broad highlight,
# no mirror. Real brushed aluminium scatters anisotropically (along the brushing); POV-Ray 3.7's
# highlight is isotropic, so this is its isotropic stand-in. The highlight follows the laser sheet,
# so the images still render over their light bands only.
workpiece:
  material: { albedo: 0.45, specular: 0.4, roughness: 0.1, metal_colour: 0.9 }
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
