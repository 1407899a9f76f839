# Stripe-extractor validation on a flat target at mid-range (povscan validate). One axis varies at
# a time from `base`; `grid` crosses skew and averaging length to reproduce O'Gorman's (1996)
# dependence of averaged-edge precision on skew angle and length.
validate:
  probe: probes/paper_probe.yaml
  target: { kind: plane, depth_mm: 150 }
  base: { noise: none, stripe_sigma_mm: 0.2, slope_deg: 0, albedo: 0.6, skew_deg: 0, average_px: 1 }
  sweeps:
    noise: [none, low, industrial_cmos, high]
    stripe_sigma_mm: [0.1, 0.2, 0.4]
    slope_deg: [0, 20, 40]
    albedo: [0.2, 0.6, 1.0]
    skew_deg: [0, 2, 5, 10, 20, 30, 45]
    average_px: [1, 2, 4, 8, 16, 32, 64]
  grid: [skew_deg, average_px]
  columns: [40, 439]
  repeats: 2
