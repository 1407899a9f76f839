# image_proc: the sensor model and the stripe extractors.
# Debian's OpenImageIO CMake config references the tool binaries and Python bindings, which
# libopenimageio-dev does not install; the two libraries are imported by hand.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIB OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIB OpenImageIO_Util REQUIRED)
add_library(povscan_image_proc sensor_model.cc stripe_extractor.cc)
target_include_directories(povscan_image_proc SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
target_link_libraries(povscan_image_proc PUBLIC povscan::core povscan::opencv
  PRIVATE ${OIIO_LIB} ${OIIO_UTIL_LIB})
add_library(povscan::image_proc ALIAS povscan_image_proc)
