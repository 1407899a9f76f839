design: { near_mm: 50, far_mm: 400, width_near_mm: 10, width_far_mm: 200, line_samples: 16, depth_pixels: 8192 }
timing: { fixed_ms: 0, per_row_us: 0, max_fps: 1e6 }
tool: { xyz: [1, 2, 3], ypr: [10, 20, 30] }
