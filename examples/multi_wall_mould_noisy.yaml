# examples/multi_wall_mould.yaml seen through the default sensor model (a typical 10-bit industrial CMOS),
# as examples/step_block_noisy.yaml sees the step block: the robust reconstruction's test scene.
# A mould with walls facing every direction: a rim round a cavity (its inner faces look +x, -x,
# +y and -y), a central island and a thin rib. Untilted passes leave the floor beside the walls
# that face across the passes in the laser's shadow; the adaptive strategy tilts and places passes
# to see it:
#
#   povscan compare-strategies examples/multi_wall_mould.yaml -o out/compare_multi_wall
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-80, -55, 0], max: [80, 55, 10] }     # floor plate: the cavity floor at z = 10
    - box: { min: [-80, -55, 10], max: [-62, 55, 45] }   # left rim (inner face looks +x)
    - box: { min: [62, -55, 10], max: [80, 55, 45] }     # right rim (looks -x)
    - box: { min: [-62, -55, 10], max: [62, -42, 45] }   # front rim (looks +y)
    - box: { min: [-62, 42, 10], max: [62, 55, 45] }     # back rim (looks -y)
    - box: { min: [-14, -18, 10], max: [14, 18, 40] }    # central island
    - box: { min: [33, -28, 10], max: [37, 28, 35] }     # thin rib along y
probe: probes/paper_probe.yaml
robot:
  model: viper_s650
  pose: { xyz: [-470, 0, 0], ypr: [0, 0, 0] }
scan:
  pattern: raster
  region: { min: [-66, -46], max: [66, 46] }
  standoff: 140
  speed: 50
  transit_speed: 150
  frame_rate: 100
  pass_overlap: 0.2
  pass_direction: y
sensor:
  preset: industrial_cmos   # PSF, ambient light, shot and read noise, dark offset, speckle, 10 bits
extractor:
  # Through this sensor the three-sample Gaussian fit's noise alone (0.032 mm at the floor, 175 mm
  # from the laser) is above the paper's 31 um; O'Gorman's is 0.58 of it on docs/validation.md's
  # planar sweep and it still gives several candidates per column (docs/robust.md).
  method: ogorman
