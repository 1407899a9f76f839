# robot: scan paths (and, later, kinematics, the rotary table and collision checks).
add_library(povscan_robot arm_plan.cc collision.cc kinematics.cc rotary_table.cc scan_path.cc
  scan_size.cc)
find_package(fcl REQUIRED)
target_link_libraries(povscan_robot PUBLIC povscan::core PRIVATE fcl)
add_library(povscan::robot ALIAS povscan_robot)
