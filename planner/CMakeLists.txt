# planner: the field-of-view model, transform T, coverage and the adaptive strategy.
add_library(povscan_planner adaptive.cc adaptive_size.cc coverage.cc fov_model.cc height_map.cc
  pass_window.cc plan_choice.cc profile_mesh.cc scan_setup.cc transform_t.cc)
target_link_libraries(povscan_planner PUBLIC povscan::core povscan::robot povscan::cloud povscan::plot
                                      PRIVATE povscan::opencv)
add_library(povscan::planner ALIAS povscan_planner)
