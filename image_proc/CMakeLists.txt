# image_proc: stripe extraction (and, later, the sensor model).
add_library(povscan_image_proc stripe_extractor.cc)
target_link_libraries(povscan_image_proc PUBLIC povscan::core povscan::opencv)
add_library(povscan::image_proc ALIAS povscan_image_proc)
