# core: shared types (errors, YAML, poses, scene, probe, ground-truth ray casting).
add_library(povscan_core
  atomic_file.cc
  calibration_target.cc
  sheet_of_light_target.cc
  csv.cc
  pose.cc
  probe.cc
  ray_caster.cc
  scene.cc
  stl_io.cc
  corner_target.cc
  stop_signals.cc
  work_limits.cc
  yaml_reader.cc
)
target_include_directories(povscan_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(povscan_core PUBLIC Eigen3::Eigen yaml-cpp PRIVATE embree)
add_library(povscan::core ALIAS povscan_core)
