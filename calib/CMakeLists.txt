# calib: calibration of the probe from rendered target images: intrinsics and distortion, the
# laser plane, the cameras' poses, hand-eye; the calibration file.
add_library(povscan_calib calibration_file.cc estimation.cc robot_bundle.cc sheet_of_light.cc
  target_detection.cc)
target_link_libraries(povscan_calib PUBLIC povscan::core povscan::image_proc povscan::opencv)
add_library(povscan::calib ALIAS povscan_calib)
