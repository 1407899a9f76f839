# dataset: labelled datasets (images, the exact truth per sensor column, the calibration, the
# frames) and scoring anyone's stripe profiles or cloud against them.
add_library(povscan_dataset benchmark.cc checksums.cc cloud_score.cc dataset_files.cc leaderboard.cc
  score.cc score_report.cc truth_files.cc)
target_link_libraries(povscan_dataset PUBLIC povscan::core povscan::image_proc povscan::cloud
  povscan::calib PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto)
add_library(povscan::dataset ALIAS povscan_dataset)
