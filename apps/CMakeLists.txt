# apps: the povscan command-line program, one file per group of subcommands.
add_executable(povscan povscan_main.cc calib_commands.cc cluster_commands.cc commands.cc dataset_commands.cc live_commands.cc
  machine_commands.cc parts_commands.cc robot_commands.cc scan_commands.cc study_commands.cc sync_commands.cc)
target_include_directories(povscan PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(povscan PRIVATE povscan::pipeline povscan::live CLI11::CLI11)
