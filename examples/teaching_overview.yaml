# Teaching demo: the pocket mould on a rotary table under a Viper s650, scanned at two table
# angles, with an overview picture from a fixed third camera every 10 frames:
#
#   povscan scan examples/teaching_overview.yaml -o out/teaching
#
# writes out/teaching/overview/overview_0000.png ... (the arm, the probe, the laser sheet and the
# part), next to the usual cloud and report. A coarse scan (5 mm between profiles) keeps it short.
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -45, 0], max: [60, 45, 10] }    # floor plate, pocket floor at z = 10
    - box: { min: [-60, -45, 10], max: [-25, 45, 35] }  # left rim
    - box: { min: [25, -45, 10], max: [60, 45, 35] }    # right rim
    - box: { min: [-25, -45, 10], max: [25, -20, 35] }  # front rim
    - box: { min: [-25, 20, 10], max: [25, 45, 35] }    # back rim
table:                    # the part stands on a disc turning about the vertical axis through (0, 0)
  center: [0, 0]
  top: 0
  radius: 110
  thickness: 30
  speed: 60               # deg/s between the two table angles
probe: probes/paper_probe.yaml
robot:
  model: viper_s650
  pose: { xyz: [-430, 0, -30], ypr: [0, 0, 0] }   # mounted level with the table's foot
scan:
  pattern: raster
  region: { min: [-55, -55], max: [55, 55] }
  standoff: 140
  speed: 50
  frame_rate: 10          # 5 mm between profiles: a quick, coarse demo
  pass_overlap: 0.2
  pass_direction: y
  table_angles: [0, 90]
overview:                 # without position and look_at the camera frames the arm and the part
  position: [400, -950, 840]
  look_at: [-170, 0, 290]
  fov_deg: 45
  width: 640
  height: 480
  every: 10
extractor:
  method: gaussian
