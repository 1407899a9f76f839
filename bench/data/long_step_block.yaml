# The step block stretched to 5.2 m along y: a 10 000-frame scan (bench/memory_bench.sh) whose
# peak memory must not grow with its length (the stream holds no image set and no cloud).
workpiece:
  albedo: 0.6
  parts:
    - box: { min: [-60, -2600, 0], max: [60, 2600, 10] }
    - box: { min: [-20, -2600, 10], max: [60, 2600, 50] }
probe: ../../examples/probes/paper_probe.yaml
scan:
  pattern: raster
  region: { min: [-30, -2550], max: [60, 2550] }
  standoff: 150
  speed: 50
  transit_speed: 150
  frame_rate: 100
  pass_overlap: 0.2
  pass_direction: y
coverage: { sample_step_mm: 2 }
