# The same sweep on a curved part: a sphere of radius 60 mm whose top is at mid-range. Along the
# laser line the surface slope changes continuously, so no single condition holds for a whole image.
validate:
  probe: probes/paper_probe.yaml
  target: { kind: sphere, depth_mm: 150, radius_mm: 60 }
  base: { noise: none, stripe_sigma_mm: 0.2, albedo: 0.6, average_px: 1 }
  sweeps:
    noise: [none, low, industrial_cmos, high]
    stripe_sigma_mm: [0.1, 0.2, 0.4]
    albedo: [0.2, 0.6, 1.0]
  columns: [40, 439]
  repeats: 2
