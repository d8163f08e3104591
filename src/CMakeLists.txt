# vlcloc::vlcloc: the header-mostly library plus its compiled parts (file I/O,
# OpenCV decoding and rendering). OpenCV and yaml-cpp stay private.
add_library(vlcloc STATIC
  version.cpp
  decoder.cpp
  decoder_overlay.cpp
  stripe_fit.cpp
  calibration_yaml.cpp
  dataset.cpp
  image_io.cpp
  simulator.cpp
  simulation.cpp
  motion.cpp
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

# vlcloc::refine: the optional Ceres refinement (include/vlcloc/refinement.hpp).
# Without Ceres the same API lives in vlcloc and reports Reason::kUnavailable, and
# vlcloc::refine is an interface target, so consumers can always link it.
target_sources(vlcloc PRIVATE refinement_unavailable.cpp)
if(VLCLOC_HAVE_CERES)
  add_library(vlcloc_refine STATIC refinement.cpp)
  target_link_libraries(vlcloc_refine PUBLIC vlcloc PRIVATE Ceres::ceres)
  target_compile_definitions(vlcloc_refine PUBLIC VLCLOC_HAVE_CERES=1)
  vlcloc_set_warnings(vlcloc_refine)
else()
  add_library(vlcloc_refine INTERFACE)
  target_link_libraries(vlcloc_refine INTERFACE vlcloc)
endif()
add_library(vlcloc::refine ALIAS vlcloc_refine)
set_target_properties(vlcloc_refine PROPERTIES EXPORT_NAME refine)
install(TARGETS vlcloc_refine EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# vlcloc::localizer: decoder + solvers + (optional) refinement joined per frame,
# and dataset replay. Apps and the Python module link it.
add_library(vlcloc_localizer STATIC localizer.cpp replay.cpp)
add_library(vlcloc::localizer ALIAS vlcloc_localizer)
target_link_libraries(vlcloc_localizer PUBLIC vlcloc vlcloc_refine PRIVATE ${OpenCV_LIBS})
set_target_properties(vlcloc_localizer PROPERTIES EXPORT_NAME localizer)
vlcloc_set_warnings(vlcloc_localizer)
install(TARGETS vlcloc_localizer EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
