# pipeline: the jobs that run the modules in order (scene file -> images -> cloud -> report).
add_library(povscan_pipeline json.cc plot.cc scan_job.cc scene_config.cc sync_run.cc sync_study.cc)
target_link_libraries(povscan_pipeline
  PUBLIC povscan::core povscan::image_proc povscan::scene_gen povscan::cloud povscan::robot povscan::sync
  PRIVATE povscan::opencv Threads::Threads)
add_library(povscan::pipeline ALIAS povscan_pipeline)
# GCC 12 reports a false -Wmaybe-uninitialized inside std::variant's copy in this file (GCC bugs
# 80635 / 105562); the members all have initialisers.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(sync_study.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
