# examples/pocket_mould.yaml in polished steel (docs/materials.md): a dim diffuse term, a sharp
# highlight tinted by the steel and a mirror reflection on every face, so that a camera sees the
# stripe on the floor mirrored in the pocket's walls (ghost stripes, #14 section 2). A workpiece
# that mirrors renders every image over its whole window (no light band).
workpiece:
  material: { albedo: 0.25, specular: 0.6, roughness: 0.02, metal_colour: 0.8, reflection: 0.6 }
  parts:
    - box: { min: [-60, -45, 0], max: [60, 45, 10] }    # floor plate, pocket floor at z = 10
    - box: { min: [-60, -45, 10], max: [-25, 45, 35] }  # left rim
    - box: { min: [25, -45, 10], max: [60, 45, 35] }    # right rim
    - box: { min: [-25, -45, 10], max: [25, -20, 35] }  # front rim
    - box: { min: [-25, 20, 10], max: [25, 45, 35] }    # back rim
probe: probes/paper_probe.yaml
scan:
  pattern: raster
  region: { min: [-50, -35], max: [50, 35] }
  standoff: 140
  speed: 50
  transit_speed: 150
  frame_rate: 100
  pass_overlap: 0.2
  pass_direction: y
