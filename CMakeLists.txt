cmake_minimum_required(VERSION 3.22)
project(povscan VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 reports false -Wmaybe-uninitialized warnings inside std::variant's copy of the workpiece's
# solids wherever a scene is copied (GCC bugs 80635 / 105562); every member has an initialiser.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-maybe-uninitialized)
endif()

option(POVSCAN_BUILD_TESTS "Build the unit tests" ON)
option(POVSCAN_BUILD_BENCH "Build the benchmarks" ON)
# scripts/sanitizers.sh: AddressSanitizer and UndefinedBehaviorSanitizer on every target (a UB
# report aborts), and with POVSCAN_FUZZ (clang) the libFuzzer targets of tests/fuzz/.
option(POVSCAN_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(POVSCAN_FUZZ "Build the libFuzzer targets (clang; implies POVSCAN_SANITIZE)" OFF)
if(POVSCAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POVSCAN_FUZZ needs clang (libFuzzer): CXX=clang++")
  endif()
  set(POVSCAN_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link
                      -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt)
endif()
if(POVSCAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# The stripe-extractor plug-in host and the plug-ins it loads stay uninstrumented in a sanitizer
# build: the host runs other people's code, whose crash must reach povscan as the signal it is (ASan
# would catch it and abort), and an instrumented plug-in cannot load into an uninstrumented host.
function(povscan_unsanitized target)
  if(POVSCAN_SANITIZE)
    # (-fno-sanitize=all also drops the fuzz build's coverage, which leaves its ignorelist unused.)
    target_compile_options(${target} PRIVATE -fno-sanitize=all -Wno-unused-command-line-argument)
    target_link_options(${target} PRIVATE -fno-sanitize=all)
  endif()
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# Debian splits OpenCV into per-module -dev packages; only libopencv-dev (which drags in VTK and
# Qt) ships the CMake config, so the modules we use are imported by hand (features2d: the blob
# detector of the circle-grid target, calib/).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(povscan_opencv INTERFACE)
target_include_directories(povscan_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
foreach(m core imgproc calib3d features2d)
  find_library(OPENCV_${m}_LIB opencv_${m} REQUIRED)
  target_link_libraries(povscan_opencv INTERFACE ${OPENCV_${m}_LIB})
endforeach()
add_library(povscan::opencv ALIAS povscan_opencv)
# imgcodecs only for the image-codec plug-in (image_proc/image_file.h) and tests: it pulls in GDAL.
find_library(OPENCV_imgcodecs_LIB opencv_imgcodecs REQUIRED)
add_library(povscan_opencv_imgcodecs INTERFACE)
target_link_libraries(povscan_opencv_imgcodecs INTERFACE ${OPENCV_imgcodecs_LIB})
add_library(povscan::opencv_imgcodecs ALIAS povscan_opencv_imgcodecs)
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # SHA-256 of datasets (dataset/checksums.h)
find_package(Threads REQUIRED)

# Where the POV-Ray templates live when running from the build tree.
set(POVSCAN_TEMPLATE_DIR "${CMAKE_SOURCE_DIR}/povray_templates")

# Modules, lowest first: a module links only to modules above it in this list.
add_subdirectory(core)
add_subdirectory(parts)
add_subdirectory(image_proc)
add_subdirectory(plot)
add_subdirectory(robot)
add_subdirectory(scene_gen)
add_subdirectory(cloud)
add_subdirectory(sync)
add_subdirectory(planner)
add_subdirectory(machining)
add_subdirectory(web)
add_subdirectory(report)
add_subdirectory(calib)
add_subdirectory(dataset)
add_subdirectory(pipeline)
add_subdirectory(live)
add_subdirectory(apps)
# Example plug-ins (stripe extractors behind image_proc/povscan_extractor_abi.h).
add_subdirectory(examples/plugins)

if(POVSCAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POVSCAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
