# vlcloc::vlcloc: the header-mostly library plus its compiled parts (file I/O,
# OpenCV decoding and rendering). OpenCV and yaml-cpp stay private.
add_library(vlcloc STATIC
  version.cpp
  calibration_yaml.cpp
  dataset.cpp
  image_io.cpp
  simulator.cpp
  simulation.cpp
)
add_library(vlcloc::vlcloc ALIAS vlcloc)
target_include_directories(vlcloc PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vlcloc PUBLIC cxx_std_17)
target_link_libraries(vlcloc PUBLIC Eigen3::Eigen PRIVATE ${OpenCV_LIBS} yaml-cpp)
target_compile_definitions(vlcloc PRIVATE VLCLOC_VERSION="${PROJECT_VERSION}")
set_target_properties(vlcloc PROPERTIES EXPORT_NAME vlcloc)
vlcloc_set_warnings(vlcloc)
install(TARGETS vlcloc EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(VLCLOC_HAVE_CERES)
  target_compile_definitions(vlcloc PRIVATE VLCLOC_HAVE_CERES)
endif()
