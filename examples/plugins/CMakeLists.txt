# Example stripe-extractor plug-ins (docs/plugins.md): shared libraries behind the C ABI of
# image_proc/povscan_extractor_abi.h, loaded by `--extractor plugin:PATH.so`.
# wcog.so: a windowed centre of gravity that copies the built-in `cog` method.
add_library(povscan_plugin_wcog MODULE wcog.c)
target_include_directories(povscan_plugin_wcog PRIVATE ${PROJECT_SOURCE_DIR}/image_proc)
set_target_properties(povscan_plugin_wcog PROPERTIES PREFIX "" OUTPUT_NAME wcog
  C_STANDARD 99 C_STANDARD_REQUIRED ON)
povscan_unsanitized(povscan_plugin_wcog)
