find_package(GTest REQUIRED)
include(GoogleTest)

add_library(povscan_test_utilities INTERFACE)
target_include_directories(povscan_test_utilities INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(povscan_test_utilities INTERFACE GTest::gtest GTest::gtest_main Eigen3::Eigen
  povscan::opencv_imgcodecs)  # tests read and write images with cv::imread / cv::imwrite directly
target_compile_definitions(povscan_test_utilities INTERFACE
  POVSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# povscan_test(<module> <name> <libs...>): tests/<module>/<name>_test.cc -> one gtest binary.
function(povscan_test module name)
  set(target ${module}_${name}_test)
  add_executable(${target} ${module}/${name}_test.cc)
  target_link_libraries(${target} PRIVATE povscan_test_utilities ${ARGN})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

povscan_test(core pose povscan::core)
povscan_test(core pov_frame povscan::core)
povscan_test(core yaml_reader povscan::core)
povscan_test(core stl_io povscan::core)
povscan_test(core ray_caster povscan::core)
povscan_test(core probe povscan::core povscan::opencv)
povscan_test(image_proc stripe_extractor povscan::image_proc)
povscan_test(image_proc sensor_model povscan::image_proc)
povscan_test(scene_gen projection povscan::scene_gen povscan::image_proc povscan::opencv)
povscan_test(scene_gen povray_runner povscan::scene_gen povscan::core povscan::opencv)
povscan_test(scene_gen pov_writer povscan::scene_gen povscan::opencv)
povscan_test(scene_gen overview povscan::scene_gen povscan::opencv)
povscan_test(scene_gen shard povscan::scene_gen)
povscan_test(cloud triangulation povscan::cloud)
povscan_test(cloud ply_io povscan::cloud)
povscan_test(cloud ground_truth povscan::cloud)
povscan_test(robot scan_path povscan::robot)
povscan_test(robot kinematics povscan::robot)
povscan_test(robot arm_plan povscan::robot)
povscan_test(robot collision povscan::robot)
povscan_test(pipeline scene_config povscan::pipeline)
povscan_test(pipeline scan_session povscan::pipeline)
povscan_test(pipeline scan_job povscan::pipeline povscan::opencv)
povscan_test(pipeline shard_merge povscan::pipeline)
povscan_test(pipeline adaptive_job povscan::pipeline)
povscan_test(sync loc_packet povscan::sync)
povscan_test(sync latching_server povscan::sync)
povscan_test(sync controller_sim povscan::sync)
povscan_test(sync pose_interpolation povscan::sync)
povscan_test(pipeline sync_study povscan::pipeline)

# The fuzz target's corpus, replayed with the regular compiler (tests/fuzz/run.sh fuzzes with clang).
add_executable(stream_decoder_replay fuzz/replay_main.cc fuzz/stream_decoder_fuzz.cc)
target_link_libraries(stream_decoder_replay PRIVATE povscan::sync)
target_include_directories(stream_decoder_replay PRIVATE ${PROJECT_SOURCE_DIR})
add_test(NAME fuzz_corpus_replay COMMAND stream_decoder_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
set_tests_properties(fuzz_corpus_replay PROPERTIES LABELS sync)

# The povscan program end to end: exit codes, messages, latch-server + controller-sim.
add_test(NAME cli_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_end_to_end PROPERTIES LABELS apps)
povscan_test(pipeline validate_job povscan::pipeline)
povscan_test(planner transform_t povscan::planner)
povscan_test(planner fov_model povscan::planner)
povscan_test(planner coverage povscan::planner)
povscan_test(planner adaptive povscan::planner)
povscan_test(machining drop_cutter povscan::machining)
povscan_test(machining roughing povscan::machining)
povscan_test(machining gcode povscan::machining)
povscan_test(machining stock_sim povscan::machining)
povscan_test(machining depth_map povscan::machining ${OIIO_LIB} ${OIIO_UTIL_LIB})
target_include_directories(machining_depth_map_test SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
povscan_test(machining cam_params povscan::machining)
povscan_test(machining toolpath povscan::machining)
find_package(nlohmann_json 3 REQUIRED)
povscan_test(pipeline machine_job povscan::pipeline povscan::opencv nlohmann_json::nlohmann_json)

# Faults during a scan (issue #19 s.4): signals, a crashing / hanging / broken-image povray stand-in,
# a full disk; every rerun resumes to a byte-identical cloud.
add_test(NAME faults_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/faults_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(faults_end_to_end PROPERTIES LABELS apps)
povscan_test(pipeline light_band povscan::pipeline povscan::opencv)
povscan_test(calib estimation povscan::calib)
povscan_test(calib calibration_file povscan::calib)
povscan_test(calib robot_bundle povscan::calib)
povscan_test(pipeline calibrate_job povscan::pipeline)

# The plots, the files beside the cloud, the page's data, the HTML report and the live server.
povscan_test(plot map_plot povscan::plot povscan::opencv)
povscan_test(cloud scan_files povscan::cloud)
povscan_test(web page_data povscan::web povscan::opencv)
povscan_test(report html_report povscan::report povscan::opencv)
povscan_test(live live_server povscan::live)
povscan_test(live live_scan povscan::live povscan::opencv)
# The pages in a real browser (headless Chromium with SwiftShader WebGL, Selenium): the live view
# of a small scan, `povscan view`, report.html from file://. Screenshots in build/web_artifacts.
add_test(NAME browser_pages COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/browser_test.py
  $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/web_artifacts)
set_tests_properties(browser_pages PROPERTIES LABELS web TIMEOUT 600)
add_test(NAME live_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/live_cli_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(live_cli PROPERTIES LABELS apps)
# Shards on real engines (#16 s.4): a one-node Slurm (a 4-task job array and the merge as a
# dependent job) and GNU parallel, each merged cloud byte-identical to a local scan. Needs root
# for the Slurm daemons (exit 77: skipped otherwise).
add_test(NAME cluster_end_to_end COMMAND ${PROJECT_SOURCE_DIR}/scripts/cluster_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_end_to_end PROPERTIES LABELS apps SKIP_RETURN_CODE 77)
