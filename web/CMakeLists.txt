# web: the browser front end (one page for the live view, `povscan view` and the HTML report) and
# the data it reads. The page's files and three.js are embedded in the library at build time, so
# the binary serves them and the report inlines them: no CDN, no files to install beside it.
find_file(THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH REQUIRED
  DOC "three.js r111 from Debian's libjs-three")
find_file(ORBIT_CONTROLS_JS OrbitControls.js PATHS /usr/share/javascript/three/examples/js/controls
  NO_DEFAULT_PATH REQUIRED DOC "three.js OrbitControls (libjs-three)")
set(WEB_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.html
  ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.css
  ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.js
  ${THREE_JS}
  ${ORBIT_CONTROLS_JS})
set(WEB_NAMES viewer.html viewer.css viewer.js three.min.js OrbitControls.js)
set(WEB_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_custom_command(OUTPUT ${WEB_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${WEB_ASSETS_CC} "-DFILES=${WEB_FILES}" "-DNAMES=${WEB_NAMES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the web page and three.js"
  VERBATIM)
add_library(povscan_web assets.cc page_data.cc ${WEB_ASSETS_CC})
target_link_libraries(povscan_web PUBLIC povscan::core povscan::cloud nlohmann_json::nlohmann_json
  PRIVATE povscan::image_proc povscan::opencv)
add_library(povscan::web ALIAS povscan_web)
