workpiece: { parts: [ { box: { min: [-15, -15, 0], max: [15, 15, 12] } } ] }
probe: probes/paper_probe.yaml
table: { center: [0, 0], top: 0, radius: 40, thickness: 10, speed: 45, acceleration: 90 }
robot: { model: viper_s850, pose: { xyz: [-450, 0, -100], ypr: [0, 0, 0] }, clearance_mm: 2 }
scan: { region: { min: [-15, -15], max: [15, 15] }, standoff: 140, speed: 40, transit_speed: 100, acceleration: 500, frame_rate: 20, pass_direction: x, turn_round: true, table_angles: [0, 90] }
overview: { every: 5, width: 64, height: 48 }
adaptive: { cell_mm: 2, tilt_step_deg: 15, offset_step_mm: 6, standoffs: [140, 180] }
sensor: { preset: low, psf_sigma_px: 0.4 }
extractor: { method: cog }
sync: { controller: { mode: react, cycle_ms: 16 }, interpolation: { interpolate: true } }
