# vlcloc::geometry: the header-only, Eigen-only layer: camera, conics and the conic
# fit, attitude, the lamp map's types, the closed-form solvers and the Cramer-Rao
# bound (include/vlcloc/{common,pose,camera,conic,conic_fit,attitude,observation,
# led_map,crlb,solvers}.hpp, solvers/). A project that has only Eigen can use it.
add_library(vlcloc_geometry INTERFACE)
add_library(vlcloc::geometry ALIAS vlcloc_geometry)
target_include_directories(vlcloc_geometry INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vlcloc_geometry INTERFACE cxx_std_17)
target_link_libraries(vlcloc_geometry INTERFACE Eigen3::Eigen)
set_target_properties(vlcloc_geometry PROPERTIES EXPORT_NAME geometry)
install(TARGETS vlcloc_geometry EXPORT vlclocGeometryTargets)

# vlcloc::core: the compiled layer above geometry (file I/O, OpenCV decoding and
# rendering). OpenCV and yaml-cpp stay private.
add_library(vlcloc STATIC
  version.cpp
  decoder.cpp
  decoder/search.cpp
  decoder/grey.cpp
  decoder/patch.cpp
  decoder/rim.cpp
  decoder/stripes.cpp
  decoder/measure.cpp
  decoder/group.cpp
  decoder/match.cpp
  decoder/filters.cpp
  decoder/track.cpp
  decoder/line_time.cpp
  decoder_overlay.cpp
  stripe_fit.cpp
  calibration_yaml.cpp
  dataset.cpp
  image_io.cpp
  png_read.cpp
  video_io.cpp
  video_h264.cpp
  dataset_convert.cpp
  simulator.cpp
  render_raster.cpp
  render_sensor.cpp
  lamp_optics.cpp
  simulation.cpp
  simulation_presets.cpp
  simulation_yaml.cpp
  motion.cpp
)
add_library(vlcloc::core ALIAS vlcloc)
target_link_libraries(vlcloc PUBLIC vlcloc_geometry PRIVATE ${OpenCV_LIBS} yaml-cpp)
target_compile_definitions(vlcloc PRIVATE VLCLOC_VERSION="${PROJECT_VERSION}")
set_target_properties(vlcloc PROPERTIES EXPORT_NAME core)
vlcloc_set_warnings(vlcloc)
install(TARGETS vlcloc EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(VLCLOC_HAVE_CERES)
  target_compile_definitions(vlcloc PRIVATE VLCLOC_HAVE_CERES)
endif()
if(VLCLOC_HAVE_LIBDEFLATE)
  # PkgConfig::LIBDEFLATE is not exported: the installed static library names the
  # shared library by path, so that its consumers link it too.
  target_link_libraries(vlcloc PRIVATE $<BUILD_INTERFACE:PkgConfig::LIBDEFLATE> $<INSTALL_INTERFACE:${LIBDEFLATE_LINK_LIBRARIES}>)
  target_compile_definitions(vlcloc PRIVATE VLCLOC_HAVE_LIBDEFLATE)
endif()
if(VLCLOC_HAVE_LIBAV)
  # Linked like libdeflate above.
  target_link_libraries(vlcloc PRIVATE $<BUILD_INTERFACE:PkgConfig::LIBAV> $<INSTALL_INTERFACE:${LIBAV_LINK_LIBRARIES}>)
  target_compile_definitions(vlcloc PRIVATE VLCLOC_HAVE_LIBAV)
endif()

# vlcloc::refine: the pose refinement (include/vlcloc/refinement.hpp), always built.
# The dense Levenberg-Marquardt (the default backend) needs no Ceres; the Ceres
# backend (refinement_ceres.cpp) is compiled in when Ceres is found, else
# RefinementBackend::kCeres answers Reason::kUnavailable.
add_library(vlcloc_refine STATIC refinement.cpp refinement_prepare.cpp)
target_link_libraries(vlcloc_refine PUBLIC vlcloc)
if(VLCLOC_HAVE_CERES)
  target_sources(vlcloc_refine PRIVATE refinement_ceres.cpp)
  target_link_libraries(vlcloc_refine PRIVATE Ceres::ceres)
  target_compile_definitions(vlcloc_refine PRIVATE VLCLOC_HAVE_CERES)
endif()
vlcloc_set_warnings(vlcloc_refine)
add_library(vlcloc::refine ALIAS vlcloc_refine)
set_target_properties(vlcloc_refine PROPERTIES EXPORT_NAME refine)
install(TARGETS vlcloc_refine EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# vlcloc::localizer: decoder + solvers + refinement joined per frame,
# and dataset replay. Apps and the Python module link it.
add_library(vlcloc_localizer STATIC localizer.cpp localizer_motion.cpp replay.cpp)
add_library(vlcloc::localizer ALIAS vlcloc_localizer)
target_link_libraries(vlcloc_localizer PUBLIC vlcloc vlcloc_refine PRIVATE ${OpenCV_LIBS})
set_target_properties(vlcloc_localizer PROPERTIES EXPORT_NAME localizer)
vlcloc_set_warnings(vlcloc_localizer)
install(TARGETS vlcloc_localizer EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# vlcloc::survey: the lamp-map survey and the code-plan check (include/vlcloc/survey.hpp).
# The fits need Ceres; without it survey_dataset reports Reason::kUnavailable.
add_library(vlcloc_lampsurvey STATIC survey_report.cpp survey_codes.cpp)
if(VLCLOC_HAVE_CERES)
  target_sources(vlcloc_lampsurvey PRIVATE survey_fit.cpp survey_start.cpp)
  target_link_libraries(vlcloc_lampsurvey PRIVATE Ceres::ceres)
else()
  target_sources(vlcloc_lampsurvey PRIVATE survey_unavailable.cpp)
endif()
add_library(vlcloc::survey ALIAS vlcloc_lampsurvey)
target_link_libraries(vlcloc_lampsurvey PUBLIC vlcloc_localizer PRIVATE ${OpenCV_LIBS})
set_target_properties(vlcloc_lampsurvey PROPERTIES EXPORT_NAME survey)
vlcloc_set_warnings(vlcloc_lampsurvey)
install(TARGETS vlcloc_lampsurvey EXPORT vlclocTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# vlcloc::vlcloc: everything in one line, the target of the umbrella header
# vlcloc/vlcloc.hpp (the survey layer and every layer below it).
add_library(vlcloc_all INTERFACE)
target_link_libraries(vlcloc_all INTERFACE vlcloc_lampsurvey)
set_target_properties(vlcloc_all PROPERTIES EXPORT_NAME vlcloc)
add_library(vlcloc::vlcloc ALIAS vlcloc_all)
install(TARGETS vlcloc_all EXPORT vlclocTargets)
