# live: the live view (`scan --live`) and `povscan view`: a pipeline observer, a bounded store,
# and an HTTP server (cpp-httplib, Debian's libcpp-httplib-dev) for the page in web/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(povscan_live folder_view.cc live_job.cc live_observer.cc live_server.cc live_state.cc)
target_link_libraries(povscan_live PUBLIC povscan::pipeline povscan::web PRIVATE PkgConfig::HTTPLIB
  Threads::Threads)
add_library(povscan::live ALIAS povscan_live)
