# scene_gen: scene + pose -> POV-Ray text, and the POV-Ray process runner.
add_library(povscan_scene_gen calibration_scene.cc frame_job.cc light_band.cc overview.cc pov_writer.cc povray_process.cc
  povray_runner.cc provenance.cc shard.cc)
target_link_libraries(povscan_scene_gen PUBLIC povscan::core povscan::robot
  PRIVATE povscan::image_proc povscan::opencv)
target_compile_definitions(povscan_scene_gen PRIVATE POVSCAN_TEMPLATE_DIR="${POVSCAN_TEMPLATE_DIR}")
add_library(povscan::scene_gen ALIAS povscan_scene_gen)
