# plot: figures as PNG (line plots, x-y maps) with titles, axes, legends; OpenCV drawing only.
add_library(povscan_plot line_plot.cc map_plot.cc)
target_link_libraries(povscan_plot PUBLIC povscan::core PRIVATE povscan::image_proc povscan::opencv)
add_library(povscan::plot ALIAS povscan_plot)
