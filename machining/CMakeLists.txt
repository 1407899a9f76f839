# machining: depth maps, z-level roughing, drop-cutter finishing, G-code and its check by rs274,
# stock-removal simulation and the comparison with the true part.
add_library(povscan_machining cam_params.cc depth_map.cc drop_cutter.cc finishing.cc gcode.cc
  height_grid.cc part_comparison.cc roughing.cc stock_sim.cc toolpath.cc)
target_link_libraries(povscan_machining PUBLIC povscan::core povscan::cloud
  PRIVATE povscan::opencv povscan::image_proc Threads::Threads)
add_library(povscan::machining ALIAS povscan_machining)
