# examples/pocket_mould.yaml seen through the default sensor model (a typical 10-bit industrial CMOS),
# as examples/step_block_noisy.yaml sees the step block: the robust reconstruction's test scene.
# A mould with a rectangular pocket, built as a union of boxes around the pocket: walls on all four
# sides, a floor 25 mm down. Walls across the laser line cast laser shadows; walls along it hide the
# floor from the camera on their side.
workpiece:
  albedo: 0.6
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
sensor:
  preset: industrial_cmos   # PSF, ambient light, shot and read noise, dark offset, speckle, 10 bits
extractor:
  # O'Gorman: through this sensor its noise is 0.58 of the Gaussian fit's (docs/validation.md's
  # planar sweep), with several candidates per column for the robust reconstruction
  # (docs/robust.md).
  method: ogorman
