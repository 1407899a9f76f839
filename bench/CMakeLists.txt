# Benchmarks: speed lives here, never in tests. Build with the project; run by hand:
#   build/bench/render_bench [CONFIG] [FRAMES]
#   build/bench/extractor_bench
#   build/bench/plan_bench [CONFIG] [REPEATS]
#   build/bench/machining_bench [THREADS] [REPEATS]
#   build/bench/live_bench DIR [REPEATS]
add_executable(render_bench render_bench.cc)
target_link_libraries(render_bench PRIVATE povscan::pipeline)
target_compile_definitions(render_bench PRIVATE POVSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(benchmark REQUIRED)
add_executable(extractor_bench extractor_bench.cc)
target_link_libraries(extractor_bench PRIVATE povscan::image_proc benchmark::benchmark)
target_compile_definitions(extractor_bench PRIVATE
  POVSCAN_WCOG_PLUGIN="$<TARGET_FILE:povscan_plugin_wcog>")
add_dependencies(extractor_bench povscan_plugin_wcog)

add_executable(plan_bench plan_bench.cc)
target_link_libraries(plan_bench PRIVATE povscan::pipeline)
target_compile_definitions(plan_bench PRIVATE POVSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(machining_bench machining_bench.cc)
target_link_libraries(machining_bench PRIVATE povscan::machining)

add_executable(live_bench live_bench.cc)
target_link_libraries(live_bench PRIVATE povscan::live)
