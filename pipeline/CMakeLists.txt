# pipeline: the jobs that run the modules in order (scene file -> images -> cloud -> report).
add_library(povscan_pipeline adaptive_job.cc json.cc plot.cc scan_job.cc scene_config.cc sync_run.cc
  sync_study.cc validate_job.cc machine_job.cc map_plot.cc)
# JSON for the machining report through nlohmann-json (Debian nlohmann-json3-dev).
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(povscan_pipeline
  PUBLIC povscan::core povscan::image_proc povscan::scene_gen povscan::cloud povscan::robot povscan::sync
  povscan::planner povscan::machining
  PRIVATE povscan::opencv Threads::Threads nlohmann_json::nlohmann_json)
add_library(povscan::pipeline ALIAS povscan_pipeline)
