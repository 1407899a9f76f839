# A small validation sweep for the tests: 80 sensor columns, a few conditions.
validate:
  probe: ../../../examples/probes/paper_probe.yaml
  target: { kind: plane, depth_mm: 150 }
  base: { noise: none, stripe_sigma_mm: 0.2, slope_deg: 0, albedo: 0.6, skew_deg: 0, average_px: 1 }
  sweeps:
    noise: [none, industrial_cmos]
    skew_deg: [0, 10]
    average_px: [1, 16]
  grid: [skew_deg, average_px]
  extractors: [cog, gaussian, steger, ogorman]
  columns: [200, 279]
  repeats: 2
