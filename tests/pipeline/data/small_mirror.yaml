# A floor and a polished wall along the laser line, 1-3 mm beside the sheet, on the small probe:
# the camera on the sheet's side of the wall sees the stripe mirrored in it (a ghost stripe,
# cloud/ghost_truth.h). One pass of two frames along y.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-40, -40, 0], max: [40, 40, 10] }
    - box: { min: [-40, -30, 10], max: [40, -20, 40], material: { albedo: 0.25, reflection: 0.6 } }
probe: small_probe.yaml
scan:
  pattern: raster
  pass_direction: y
  region: { min: [-2, -19], max: [2, -17.5] }
  standoff: 150
  speed: 50
  frame_rate: 25
  acceleration: 0
