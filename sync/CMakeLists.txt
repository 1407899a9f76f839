# sync: the LOC/FIN protocol, the controller simulator, the latching server, pose interpolation.
add_library(povscan_sync controller_sim.cc latching_server.cc loc_packet.cc pose_interpolation.cc
  stream_decoder.cc)
target_link_libraries(povscan_sync PUBLIC povscan::core PRIVATE Threads::Threads)
add_library(povscan::sync ALIAS povscan_sync)
