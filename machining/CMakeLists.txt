# machining: depth maps, z-level roughing, drop-cutter finishing, G-code and its check by rs274,
# stock-removal simulation and the comparison with the true part.
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_library(OIIO_LIB OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIB OpenImageIO_Util REQUIRED)
add_library(povscan_machining cam_params.cc depth_map.cc drop_cutter.cc finishing.cc gcode.cc
  height_grid.cc part_comparison.cc roughing.cc stock_sim.cc toolpath.cc)
target_include_directories(povscan_machining SYSTEM PRIVATE ${OIIO_INCLUDE_DIR})
target_link_libraries(povscan_machining PUBLIC povscan::core povscan::cloud
  PRIVATE povscan::opencv ${OIIO_LIB} ${OIIO_UTIL_LIB} Threads::Threads)
add_library(povscan::machining ALIAS povscan_machining)
