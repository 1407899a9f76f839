# cloud: triangulation, the point cloud, PLY, and comparison with ground truth.
add_library(povscan_cloud ghost_truth.cc ground_truth.cc free_space.cc ply_io.cc ply_points.cc rejection.cc scan_files.cc stripe_score.cc
  triangulation.cc two_camera.cc cross_selection.cc laser_shadow.cc view_error.cc)
target_link_libraries(povscan_cloud PUBLIC povscan::core povscan::image_proc)
add_library(povscan::cloud ALIAS povscan_cloud)
