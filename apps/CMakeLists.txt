# apps: the povscan command-line program.
add_executable(povscan povscan_main.cc)
target_link_libraries(povscan PRIVATE povscan::pipeline CLI11::CLI11)
