workpiece: { albedo: 0.5, parts: [ { box: { min: [-20, -20, 0], max: [20, 20, 10] } }, { sphere: { center: [0, 0, 10], radius: 8 } }, { cylinder: { from: [10, 10, 10], to: [10, 10, 20], radius: 3 } } ] }
probe: { design: { near_mm: 71, far_mm: 242, width_near_mm: 31, width_far_mm: 83, line_samples: 96, depth_pixels: 128 } }
scan: { pattern: spiral, region: { min: [-20, -20], max: [20, 20] }, standoff: 150, speed: 50, frame_rate: 50, pass_overlap: 0.3 }
coverage: { sample_step_mm: 1, tolerance_mm: 0.5 }
