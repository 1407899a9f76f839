# pipeline: the jobs that run the modules in order (scene file -> images -> cloud -> report).
add_library(povscan_pipeline adaptive_job.cc benchmark_job.cc calibrate_job.cc dataset_job.cc files.cc html_report.cc image_stream.cc jobs.cc render_stage.cc
  scan_job.cc scan_report.cc scan_session.cc scene_config.cc sheet_of_light_job.cc sync_run.cc sync_study.cc
  validate_job.cc
  material_study.cc machine_job.cc shard_merge.cc strategy_table.cc parts_job.cc slurm_job.cc work_checks.cc)
target_link_libraries(povscan_pipeline
  PUBLIC povscan::core povscan::image_proc povscan::scene_gen povscan::cloud povscan::robot povscan::sync
  povscan::planner povscan::plot povscan::report povscan::machining povscan::calib povscan::dataset nlohmann_json::nlohmann_json
  PRIVATE povscan::opencv povscan::parts Threads::Threads)
add_library(povscan::pipeline ALIAS povscan_pipeline)
