# An outside project that uses only vlcloc::geometry: Eigen must be all it needs.
# Finding OpenCV, yaml-cpp or Ceres is disabled, so a package config that asked for
# them would fail here.
cmake_minimum_required(VERSION 3.18)
project(vlcloc_geometry_consumer LANGUAGES CXX)
set(CMAKE_DISABLE_FIND_PACKAGE_OpenCV ON)
set(CMAKE_DISABLE_FIND_PACKAGE_yaml-cpp ON)
set(CMAKE_DISABLE_FIND_PACKAGE_Ceres ON)
find_package(vlcloc CONFIG REQUIRED COMPONENTS geometry)
if(TARGET vlcloc::vlcloc)
  message(FATAL_ERROR "COMPONENTS geometry loaded the compiled targets too")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vlcloc::geometry)
