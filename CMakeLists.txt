cmake_minimum_required(VERSION 3.18)
project(vlcloc VERSION 0.1.0 DESCRIPTION "Camera-based visible light positioning" LANGUAGES CXX)

# ---- Options ------------------------------------------------------------------
set(_vlcloc_top OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_vlcloc_top ON)
endif()
option(VLCLOC_BUILD_APPS "Build the command-line apps" ${_vlcloc_top})
option(VLCLOC_BUILD_TESTS "Build the test suite" ${_vlcloc_top})
option(VLCLOC_BUILD_BENCHMARKS "Build the Google Benchmark suite" OFF)
option(VLCLOC_BUILD_PYTHON "Build the Python module vlcloc._core" OFF)
option(VLCLOC_PYTHON_TIMING "Add vlcloc._core._timing, the C++ loops of benchmarks/python_overhead.py" OFF)
option(VLCLOC_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(VLCLOC_WARNINGS_AS_ERRORS "Treat warnings as errors in vlcloc's own targets" OFF)
set(VLCLOC_WITH_CERES "AUTO" CACHE STRING
    "Build the refinement's Ceres backend and the survey's fits: AUTO (when found), ON, OFF")
set_property(CACHE VLCLOC_WITH_CERES PROPERTY STRINGS AUTO ON OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static library also goes into the Python module

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(VlclocWarnings)

# ---- Dependencies (all from Debian bookworm packages) --------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig QUIET)
include(VlclocOptionalPackage)
# libdeflate (Debian libdeflate-dev; libtiff, and so OpenCV, depends on it) inflates
# the datasets' PNGs for the fast reader (src/png_read.cpp, docs/dataset.md);
# without it OpenCV reads them. libspng (libspng-dev) only for bench_dataset's comparison.
vlcloc_optional_pkg_config(LIBDEFLATE LIBDEFLATE "fast PNG reader (libdeflate)" libdeflate)
# FFmpeg's libraries (Debian libavcodec-dev, libavformat-dev, libswscale-dev; OpenCV's
# videoio depends on them) encode H.264 with x264's quality setting (src/video_h264.cpp),
# which OpenCV 4.6's writer lacks; without them H.264 cannot be written (FFV1 can).
vlcloc_optional_pkg_config(LIBAV LIBAV "H.264 writer with a quality setting (libavcodec)" libavformat libavcodec
                           libavutil libswscale)
set(VLCLOC_HAVE_CERES OFF)
if(NOT VLCLOC_WITH_CERES STREQUAL "OFF")
  if(VLCLOC_WITH_CERES STREQUAL "ON")
    find_package(Ceres 2 REQUIRED)
  else()
    find_package(Ceres 2 QUIET)
  endif()
  if(Ceres_FOUND)
    set(VLCLOC_HAVE_CERES ON)
  endif()
endif()
message(STATUS "vlcloc: Ceres (refinement backend, survey) ${VLCLOC_HAVE_CERES}")

# ---- Sanitizers (CMakePresets.json: asan, tsan, fuzz; docs/robustness.md) ----------
# Applied to every target of this project (the library, tests, apps, fuzzers);
# Debian's OpenCV/yaml-cpp/Ceres stay uninstrumented.
set(VLCLOC_SANITIZE "" CACHE STRING "Sanitizers for vlcloc's own targets, e.g. address,undefined or thread")
if(VLCLOC_SANITIZE)
  add_compile_options(-fsanitize=${VLCLOC_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${VLCLOC_SANITIZE})
endif()
if(VLCLOC_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "VLCLOC_BUILD_FUZZERS needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# ---- Library ---------------------------------------------------------------------
add_subdirectory(src)

if(VLCLOC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(VLCLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VLCLOC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# Fuzz targets (libFuzzer) with VLCLOC_BUILD_FUZZERS; with tests only, the same
# targets as plain programs that replay the seed corpora and regression inputs.
if(VLCLOC_BUILD_FUZZERS OR VLCLOC_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
if(VLCLOC_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

# ---- Install + package config ------------------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/vlcloc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Two export sets, so that find_package(vlcloc COMPONENTS geometry) asks for Eigen alone.
install(EXPORT vlclocGeometryTargets NAMESPACE vlcloc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vlcloc)
install(EXPORT vlclocTargets NAMESPACE vlcloc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vlcloc)
configure_package_config_file(cmake/vlclocConfig.cmake.in ${PROJECT_BINARY_DIR}/vlclocConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vlcloc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vlclocConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vlclocConfig.cmake ${PROJECT_BINARY_DIR}/vlclocConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vlcloc)
