# A slot 16 mm wide and 10 mm deep between two rims, on the small probe: one pass of 33 frames
# along the slot (0.5 mm apart), for the machining job's end-to-end test.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-30, -30, 0], max: [30, 30, 10] }    # plate, slot floor at z = 10
    - box: { min: [-30, -30, 10], max: [-8, 30, 20] }   # left rim
    - box: { min: [8, -30, 10], max: [30, 30, 20] }     # right rim
probe: small_probe.yaml
scan:
  pattern: raster
  region: { min: [-14, -8], max: [14, 8] }
  standoff: 150
  speed: 12.5
  frame_rate: 25
  acceleration: 0
  pass_overlap: 0.2
