# pipeline: the jobs that run the modules in order (scene file -> images -> cloud -> report).
add_library(povscan_pipeline adaptive_job.cc calibrate_job.cc json.cc plot.cc scan_job.cc scene_config.cc sync_run.cc
  sync_study.cc validate_job.cc)
target_link_libraries(povscan_pipeline
  PUBLIC povscan::core povscan::image_proc povscan::scene_gen povscan::cloud povscan::robot povscan::sync
  povscan::planner povscan::calib
  PRIVATE povscan::opencv Threads::Threads)
add_library(povscan::pipeline ALIAS povscan_pipeline)
