find_package(Catch2 2 REQUIRED)
include(Catch)

# One test file per concept header; files of one layer share an executable, compiled as
# one translation unit (UNITY_BUILD). Every test file includes the header-only geometry
# and solvers, and instantiating their Eigen templates is most of a test file's compile
# time (a 50-line test took as long as a 350-line one): one unity file pays it once.
add_library(vlcloc_test_main STATIC main.cpp)
target_link_libraries(vlcloc_test_main PUBLIC Catch2::Catch2)
# C++17 here too: Catch2 v2 compiles its std::string_view printer only under C++17, and
# the tests print string_views (clang's default is still C++14).
target_compile_features(vlcloc_test_main PUBLIC cxx_std_17)
target_include_directories(vlcloc_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

function(vlcloc_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE vlcloc_test_main vlcloc::core ${T_LIBS})
  vlcloc_set_warnings(${name})
  target_compile_definitions(${name} PRIVATE VLCLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  list(LENGTH T_SOURCES n)
  if(n GREATER 1)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: ")
endfunction()

# Geometry and closed-form solvers (the Eigen-only layer).
vlcloc_add_test(test_geometry
  SOURCES test_camera.cpp test_pose.cpp test_conic.cpp test_conic_fit.cpp test_attitude.cpp
          test_solver_patent.cpp test_solver_exact.cpp test_solver_pnp.cpp
          test_solver_p3p.cpp test_solver_up2p.cpp
  LIBS ${OpenCV_LIBS})
vlcloc_add_test(test_dataset SOURCES test_dataset.cpp LIBS ${OpenCV_LIBS})
vlcloc_add_test(test_simulator SOURCES test_simulator.cpp LIBS ${OpenCV_LIBS})
vlcloc_add_test(test_lamp_optics SOURCES test_lamp_optics.cpp)
vlcloc_add_test(test_refinement SOURCES test_refinement.cpp test_refinement_centres.cpp test_motion.cpp test_dual.cpp
                test_column_dots.cpp LIBS vlcloc::refine)
# test_dual.cpp tests the refinement's private model headers (src/), and with Ceres
# compares them with ceres::Jet; test_column_dots.cpp src/column_dots.hpp.
target_include_directories(test_refinement PRIVATE ${PROJECT_SOURCE_DIR}/src)
if(VLCLOC_HAVE_CERES)
  target_link_libraries(test_refinement PRIVATE Ceres::ceres)
  target_compile_definitions(test_refinement PRIVATE VLCLOC_HAVE_CERES)
endif()
vlcloc_add_test(test_decoder SOURCES test_decoder.cpp test_decoder_large.cpp LIBS ${OpenCV_LIBS})
# test_decoder_large checks the search's reduced image (src/decoder/stages.hpp) against cv::resize.
target_include_directories(test_decoder PRIVATE ${PROJECT_SOURCE_DIR}/src)
vlcloc_add_test(test_decoder_real_optics SOURCES test_decoder_real_optics.cpp LIBS ${OpenCV_LIBS})
vlcloc_add_test(test_localizer SOURCES test_localizer.cpp test_localizer_centres.cpp test_localizer_track.cpp LIBS vlcloc::localizer)
vlcloc_add_test(test_robustness SOURCES test_robustness.cpp LIBS vlcloc::localizer)
vlcloc_add_test(test_video SOURCES test_video.cpp LIBS vlcloc::localizer ${OpenCV_LIBS})
vlcloc_add_test(test_survey SOURCES test_survey.cpp LIBS vlcloc::survey)

# Every C++ block of README.md, compiled (and the first one run).
add_subdirectory(readme)

# An outside project that does find_package(vlcloc CONFIG REQUIRED) against an
# installed tree, then builds and runs.
add_test(NAME find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DVLCLOC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_work
    -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.cmake)
set_tests_properties(find_package_consumer PROPERTIES TIMEOUT 600)
# The same for an outside project that links only vlcloc::geometry (Eigen alone).
add_test(NAME find_package_geometry_consumer
  COMMAND ${CMAKE_COMMAND}
    -DVLCLOC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package_geometry
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_geometry_work
    -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.cmake)
set_tests_properties(find_package_geometry_consumer PROPERTIES TIMEOUT 600)
# vlcloc_replay on broken datasets: exit status and message for each kind of damage.
if(VLCLOC_BUILD_APPS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME replay_cli_bad_datasets
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/apps/replay_cli_test.py
              $<TARGET_FILE_DIR:vlcloc_replay> ${CMAKE_CURRENT_BINARY_DIR}/replay_cli_work)
    set_tests_properties(replay_cli_bad_datasets PROPERTIES TIMEOUT 600)
  endif()
endif()
