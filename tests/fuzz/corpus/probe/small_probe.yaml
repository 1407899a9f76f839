# The paper's probe figures on a 96 x 128 sensor, so that end-to-end tests render quickly.
design: { near_mm: 71, far_mm: 242, width_near_mm: 31, width_far_mm: 83, line_samples: 96, depth_pixels: 128 }
laser: { fan_half_angle_deg: 15, stripe_sigma_mm: 0.6, peak_irradiance: 0.7, reference_distance_mm: 150 }
