# report: the self-contained report.html of every job (below pipeline/, which calls it).
add_library(povscan_report html_report.cc)
target_link_libraries(povscan_report PUBLIC povscan::web povscan::cloud nlohmann_json::nlohmann_json)
add_library(povscan::report ALIAS povscan_report)
