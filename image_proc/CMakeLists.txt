# image_proc: the sensor model and the stripe extractors.
# Debian's OpenImageIO CMake config references the tool binaries and Python bindings, which
# libopenimageio-dev does not install; the two libraries are imported by hand.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIB OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIB OpenImageIO_Util REQUIRED)
# The codecs are a plug-in loaded on first use (image_file.h): OpenImageIO and imgcodecs pull in
# about 230 shared libraries that commands touching no image should not load.
add_library(povscan_image_codecs MODULE image_codecs_plugin.cc)
target_include_directories(povscan_image_codecs SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
target_include_directories(povscan_image_codecs PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(povscan_image_codecs PRIVATE povscan::opencv povscan::opencv_imgcodecs
  ${OIIO_LIB} ${OIIO_UTIL_LIB})
# Stripe-extractor plug-ins run in a host process of their own (extractor_plugin.h,
# docs/plugins.md): it needs only the C library and libdl.
add_executable(povscan_extractor_host extractor_host_main.cc)
target_include_directories(povscan_extractor_host PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(povscan_extractor_host PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
povscan_unsanitized(povscan_extractor_host)
add_library(povscan_image_proc extractor_plugin.cc image_file.cc sensor_model.cc
  stripe_extractor.cc stripe_quality.cc)
target_link_libraries(povscan_image_proc PUBLIC povscan::core povscan::opencv PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(povscan_image_proc
  PRIVATE POVSCAN_IMAGE_CODECS_MODULE="$<TARGET_FILE:povscan_image_codecs>"
          POVSCAN_EXTRACTOR_HOST="$<TARGET_FILE:povscan_extractor_host>")
add_dependencies(povscan_image_proc povscan_image_codecs povscan_extractor_host)
add_library(povscan::image_proc ALIAS povscan_image_proc)
