# Machining parameters for `povscan machine DIR --params examples/machining.yaml -o OUT`, with the
# names CAM users know. Every key is optional; these are the defaults. Lengths in mm, feeds in
# mm/min, spindle speeds in rpm. Flags (--tool, --step-over, ...) override the file.
stock_allowance: 0.3     # left on the part by roughing
stock_top_margin: 1      # the stock's top above the part's highest measured point
safe_height: 5           # retract plane above the stock's top
max_path_points: 20000000
depth_map: { cell: 0.25, guard_cells: 1 }
roughing:
  enabled: true
  tool_type: flat        # ball | flat
  tool_diameter: 6
  tool_number: 1
  step_down: 2
  step_over: 0           # 0: 40 % of the tool diameter (at most its radius)
  feed_rate: 1200
  plunge_rate: 300
  spindle_speed: 12000
finishing:
  enabled: true
  tool_type: ball
  tool_diameter: 6
  tool_number: 2
  step_over: 0.5         # between raster lines (along y)
  sample_step: 0         # between drop points along a line; 0: the depth map's cell
  feed_rate: 1000
  plunge_rate: 300
  spindle_speed: 12000
simulation: { cell: 0.05, gouge_tolerance: 0.02 }
