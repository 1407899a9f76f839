# povscan material-study (docs/material_study.md, issue #14 section 3): every extractor, with and
# without the robust reconstruction, on a floor beside a wall (core/corner_target.h) in polished
# steel, varying one axis at a time from `base`. Each condition is 8 laser frames over the
# corner, rendered once with povray through the sensor model; every extractor and robust setting
# reconstructs the same images.
material_study:
  probe: probes/paper_probe.yaml
  noise: industrial_cmos      # the sensor preset of every render (none: ideal images)
  standoff_mm: 150            # from the laser origin to the floor
  frames: 8                   # laser frames per condition, 1 mm apart along the wall
  target: { wall_height_mm: 25, foot_x_mm: 10 }   # the wall's face meets the floor 10 mm along the line
  base: { albedo: 0.25, specular: 0.6, roughness: 0.02, metal_colour: 0.8, reflection: 0.6, wall_angle_deg: 90 }
  sweeps:
    specular: [0, 0.2, 0.6, 1.5, 4]
    roughness: [0.005, 0.02, 0.05, 0.15]
    reflection: [0, 0.1, 0.3, 0.6, 0.9]
    wall_angle_deg: [45, 60, 75, 90]
  extractors: [peak, cog, parabola, gaussian, blais_rioux, steger, ogorman]
  robust: [false, true]
