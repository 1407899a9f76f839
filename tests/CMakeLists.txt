find_package(GTest REQUIRED)
include(GoogleTest)

add_library(povscan_test_utilities INTERFACE)
target_include_directories(povscan_test_utilities INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(povscan_test_utilities INTERFACE GTest::gtest GTest::gtest_main Eigen3::Eigen
  povscan::opencv_imgcodecs)  # tests read and write images with cv::imread / cv::imwrite directly
target_compile_definitions(povscan_test_utilities INTERFACE
  POVSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# povscan_test(<module> <name> <libs...> [RENDERS <gtest filter>]): tests/<module>/<name>_test.cc
# -> one gtest binary. The cases that render with povray (RENDERS, "*" for all) carry the
# label `renders` instead of the module (ctest takes one label through gtest_discover_tests), which
# the sanitizer run leaves out (scripts/sanitizers.sh).
function(povscan_test module name)
  cmake_parse_arguments(ARG "" "RENDERS" "" ${ARGN})
  set(target ${module}_${name}_test)
  add_executable(${target} ${module}/${name}_test.cc)
  target_link_libraries(${target} PRIVATE povscan_test_utilities ${ARG_UNPARSED_ARGUMENTS})
  if(ARG_RENDERS STREQUAL "*")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS renders)
  elseif(ARG_RENDERS)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_RENDERS}"
                         PROPERTIES LABELS renders)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_RENDERS}"
                         PROPERTIES LABELS ${module})
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
  endif()
endfunction()

povscan_test(core atomic_file povscan::core)
povscan_test(core pose povscan::core)
povscan_test(core pov_frame povscan::core)
povscan_test(core yaml_reader povscan::core)
povscan_test(core stl_io povscan::core)
povscan_test(core ray_caster povscan::core)
povscan_test(core probe povscan::core povscan::opencv)
povscan_test(core work_limits povscan::core)
povscan_test(core calibration_target povscan::core)
povscan_test(parts prism povscan::parts)
povscan_test(parts random_mould povscan::parts)
povscan_test(core corner_target povscan::core)
povscan_test(image_proc stripe_extractor povscan::image_proc)
povscan_test(image_proc stripe_quality povscan::image_proc)
povscan_test(image_proc sensor_model povscan::image_proc)
# Test-only broken plug-ins (tests/image_proc/plugins/bad_plugin.c), one library per fault, and the
# plug-in tests against the example plug-in and them.
set(POVSCAN_BAD_PLUGINS wrong_abi no_entry nan out_of_range crash hang fail)
foreach(kind ${POVSCAN_BAD_PLUGINS})
  add_library(bad_plugin_${kind} MODULE image_proc/plugins/bad_plugin.c)
  string(TOUPPER ${kind} upper)
  target_compile_definitions(bad_plugin_${kind} PRIVATE BAD_${upper})
  target_include_directories(bad_plugin_${kind} PRIVATE ${PROJECT_SOURCE_DIR}/image_proc)
  set_target_properties(bad_plugin_${kind} PROPERTIES PREFIX "" OUTPUT_NAME bad_${kind}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  povscan_unsanitized(bad_plugin_${kind})
endforeach()
povscan_test(image_proc extractor_plugin povscan::image_proc)
target_compile_definitions(image_proc_extractor_plugin_test PRIVATE
  POVSCAN_WCOG_PLUGIN="$<TARGET_FILE:povscan_plugin_wcog>"
  POVSCAN_BAD_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")
add_dependencies(image_proc_extractor_plugin_test povscan_plugin_wcog)
foreach(kind ${POVSCAN_BAD_PLUGINS})
  add_dependencies(image_proc_extractor_plugin_test bad_plugin_${kind})
endforeach()
povscan_test(scene_gen projection povscan::scene_gen povscan::image_proc povscan::opencv
  RENDERS "*")
povscan_test(scene_gen povray_runner povscan::scene_gen povscan::core povscan::opencv RENDERS "*")
povscan_test(scene_gen pov_writer povscan::scene_gen povscan::opencv
  RENDERS "PovWriterTest.MeshRendersLikeTheSameBox")
povscan_test(scene_gen overview povscan::scene_gen povscan::opencv RENDERS "OverviewSceneTest.*")
povscan_test(scene_gen shard povscan::scene_gen)
povscan_test(scene_gen materials povscan::scene_gen povscan::opencv RENDERS "MaterialsRenderTest.*")
povscan_test(cloud triangulation povscan::cloud)
povscan_test(cloud two_camera povscan::cloud)
povscan_test(cloud free_space povscan::cloud)
povscan_test(cloud cross_selection povscan::cloud)
povscan_test(cloud laser_shadow povscan::cloud)
povscan_test(cloud ply_io povscan::cloud)
povscan_test(cloud ply_points povscan::cloud)
# cloud.ply in Open3D's legacy and tensor readers, every attribute, and Poisson meshing (#12 s.4).
add_test(NAME cloud_open3d COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cloud/open3d_test.py
  $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cloud_open3d PROPERTIES LABELS renders SKIP_RETURN_CODE 77)
# The same cloud in CloudCompare (command-line mode) and MeshLab (meshlabserver, Screened Poisson).
add_test(NAME cloud_cloudcompare_meshlab COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/cloud/cloudcompare_meshlab_test.py $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cloud_cloudcompare_meshlab PROPERTIES LABELS renders SKIP_RETURN_CODE 77)
povscan_test(cloud ground_truth povscan::cloud)
povscan_test(cloud ghost_truth povscan::cloud)
povscan_test(cloud view_error povscan::cloud)
povscan_test(robot scan_path povscan::robot)
povscan_test(robot kinematics povscan::robot)
povscan_test(robot arm_plan povscan::robot)
povscan_test(robot collision povscan::robot)
povscan_test(robot scan_size povscan::robot)
povscan_test(pipeline scene_config povscan::pipeline)
povscan_test(pipeline scan_session povscan::pipeline)
povscan_test(pipeline scan_job povscan::pipeline povscan::opencv
  RENDERS "ScanJobTest.*:ScanJobSensorTest.*:ScanJobTableTest.*:ScanJobMirrorTest.*")
povscan_test(pipeline shard_merge povscan::pipeline RENDERS "*")
povscan_test(pipeline parts_job povscan::pipeline povscan::parts)
povscan_test(pipeline adaptive_job povscan::pipeline
  RENDERS "AdaptiveJobTest.BothStagesCoverWhatTheRasterCannot")
povscan_test(sync loc_packet povscan::sync)
povscan_test(sync latching_server povscan::sync)
povscan_test(sync controller_sim povscan::sync)
povscan_test(sync pose_interpolation povscan::sync)
povscan_test(pipeline sync_study povscan::pipeline RENDERS "SyncRunTest.ScanWithLatchedPoses")

# Fuzz targets, tests/fuzz/<name>_fuzz.cc: each corpus (tests/fuzz/corpus/<name>/) replayed as a
# test with any compiler; with POVSCAN_FUZZ (clang) also the libFuzzer binary <name>_fuzz, which
# tests/fuzz/run.sh and scripts/fuzz_long.sh run.
function(povscan_fuzz name)
  foreach(kind replay fuzz)
    if(kind STREQUAL "fuzz" AND NOT POVSCAN_FUZZ)
      continue()
    endif()
    set(target ${name}_${kind})
    if(kind STREQUAL "replay")
      add_executable(${target} fuzz/replay_main.cc fuzz/${name}_fuzz.cc)
    else()
      add_executable(${target} fuzz/${name}_fuzz.cc)
      target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    endif()
    target_link_libraries(${target} PRIVATE ${ARGN})
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      POVSCAN_FUZZ_BASE="${PROJECT_SOURCE_DIR}/examples")
  endforeach()
  add_test(NAME fuzz_${name}_replay
           COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
  set_tests_properties(fuzz_${name}_replay PROPERTIES LABELS fuzz)
endfunction()
povscan_fuzz(stream_decoder povscan::sync)
povscan_fuzz(stl povscan::core)
povscan_fuzz(ply povscan::cloud)
povscan_fuzz(probe povscan::planner)
povscan_fuzz(scene povscan::pipeline)
povscan_fuzz(profiles povscan::dataset)

# The povscan program end to end: exit codes, messages, latch-server + controller-sim.
add_test(NAME cli_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_end_to_end PROPERTIES LABELS renders)
# Hostile inputs (#19): every size-driving key refused in one line, extreme valid values planned.
add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/bad_input_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_bad_input PROPERTIES LABELS apps)
# The HALCON-style one-scan calibration (#13 s.3) through the CLI on real renders, and its refusals.
add_test(NAME cli_sheet_of_light COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/sheet_of_light_cli_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_sheet_of_light PROPERTIES LABELS renders)
# Plug-in extractors (#12 s.3): the example plug-in against its built-in twin in validate and scan,
# and every broken plug-in refused in one line.
add_test(NAME cli_plugins COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/plugin_test.sh
  $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:povscan_plugin_wcog>
  ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set_tests_properties(cli_plugins PROPERTIES LABELS renders)
# povscan benchmark (#12 s.5): the plug-in beside its twin, the datasets' hashes, bad input.
add_test(NAME cli_benchmark COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/benchmark_test.sh
  $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:povscan_plugin_wcog>
  ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set_tests_properties(cli_benchmark PROPERTIES LABELS renders)
povscan_test(pipeline validate_job povscan::pipeline
  RENDERS "ValidateJobTest.SmallSweep*:ValidateJobTest.ReportNames*:ValidateJobTest.Shards*")
povscan_test(planner transform_t povscan::planner)
povscan_test(planner fov_model povscan::planner)
povscan_test(planner coverage povscan::planner)
povscan_test(planner adaptive povscan::planner)
povscan_test(planner profile_mesh povscan::planner)
povscan_test(planner pass_window povscan::planner)
povscan_test(planner plan_choice povscan::planner)
povscan_test(planner adaptive_size povscan::planner povscan::opencv)
povscan_test(machining drop_cutter povscan::machining)
povscan_test(machining roughing povscan::machining)
povscan_test(machining gcode povscan::machining)
povscan_test(machining stock_sim povscan::machining)
povscan_test(machining depth_map povscan::machining ${OIIO_LIB} ${OIIO_UTIL_LIB})
target_include_directories(machining_depth_map_test SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
povscan_test(machining cam_params povscan::machining)
povscan_test(machining toolpath povscan::machining)
find_package(nlohmann_json 3 REQUIRED)
povscan_test(pipeline material_study povscan::pipeline nlohmann_json::nlohmann_json
  RENDERS "MaterialStudyTest.SmallStudy*")
povscan_test(pipeline machine_job povscan::pipeline povscan::opencv nlohmann_json::nlohmann_json
  RENDERS "MachineJobTest.*")

# Faults during a scan (issue #19 s.4): signals, a crashing / hanging / broken-image povray stand-in,
# a full disk; every rerun resumes to a byte-identical cloud.
add_test(NAME faults_end_to_end COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/faults_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(faults_end_to_end PROPERTIES LABELS renders)
povscan_test(pipeline light_band povscan::pipeline povscan::opencv RENDERS "*")
povscan_test(calib estimation povscan::calib)
povscan_test(calib calibration_file povscan::calib)
povscan_test(calib robot_bundle povscan::calib)
povscan_test(calib sheet_of_light povscan::calib)
povscan_test(calib target_detection povscan::calib povscan::image_proc povscan::opencv)
povscan_test(pipeline calibrate_job povscan::pipeline RENDERS "*")
povscan_test(dataset truth_files povscan::dataset povscan::opencv)
povscan_test(dataset score povscan::dataset)
povscan_test(dataset benchmark povscan::dataset)
povscan_test(pipeline dataset_job povscan::pipeline povscan::opencv RENDERS "*")
# povscan dataset and score end to end: a tiny dataset, both scorings, every bad input (#12).
add_test(NAME dataset_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/dataset_cli_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(dataset_cli PROPERTIES LABELS renders)
# The Python example on a tiny noisy dataset: OpenCV and numpy alone read it, its own extractor is
# scored by povscan score, one image's true stripe triangulates onto the truth within 1 um.
add_test(NAME python_dataset_example COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/examples/python/score_example.py ${CMAKE_BINARY_DIR}/python_example_dataset
  --povscan $<TARGET_FILE:povscan> --make ${PROJECT_SOURCE_DIR}/tests/pipeline/data/small_step_noisy.yaml
  --check)
set_tests_properties(python_dataset_example PROPERTIES LABELS renders)

# The plots, the files beside the cloud, the page's data, the HTML report and the live server.
povscan_test(plot map_plot povscan::plot povscan::opencv)
povscan_test(plot line_plot povscan::plot povscan::opencv)
povscan_test(cloud scan_files povscan::cloud)
povscan_test(web page_data povscan::web povscan::opencv)
povscan_test(report html_report povscan::report povscan::opencv)
povscan_test(live live_server povscan::live)
povscan_test(live live_scan povscan::live povscan::opencv RENDERS "*")
# The pages in a real browser (headless Chromium with SwiftShader WebGL, Selenium): the live view
# of a small scan, `povscan view`, report.html from file://. Screenshots in build/web_artifacts.
add_test(NAME browser_pages COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/browser_test.py
  $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/web_artifacts)
set_tests_properties(browser_pages PROPERTIES LABELS renders TIMEOUT 600)
add_test(NAME live_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/live_cli_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(live_cli PROPERTIES LABELS renders)
# Shards on real engines (#16 s.4): a one-node Slurm (a 4-task job array and the merge as a
# dependent job) and GNU parallel, each merged cloud byte-identical to a local scan. Needs root
# for the Slurm daemons (exit 77: skipped otherwise).
add_test(NAME cluster_end_to_end COMMAND ${PROJECT_SOURCE_DIR}/scripts/cluster_test.sh $<TARGET_FILE:povscan> ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_end_to_end PROPERTIES LABELS renders SKIP_RETURN_CODE 77)
