# parts: generated test parts (random 2.5D moulds) as exact geometry.
add_library(povscan_parts prism.cc random_mould.cc)
target_link_libraries(povscan_parts PUBLIC povscan::core)
add_library(povscan::parts ALIAS povscan_parts)
