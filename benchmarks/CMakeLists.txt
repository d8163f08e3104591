find_package(benchmark REQUIRED)

function(vlcloc_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vlcloc::core benchmark::benchmark ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  vlcloc_set_warnings(${name})
endfunction()
vlcloc_add_benchmark(bench_decoder ${OpenCV_LIBS})
vlcloc_add_benchmark(decoder_accuracy ${OpenCV_LIBS})
vlcloc_add_benchmark(real_optics_accuracy ${OpenCV_LIBS})
vlcloc_add_benchmark(bench_simulator)
vlcloc_add_benchmark(bench_dataset ${OpenCV_LIBS})
# libspng beside OpenCV's and vlcloc's PNG readers, when installed (libspng-dev).
if(PkgConfig_FOUND)
  pkg_check_modules(SPNG QUIET IMPORTED_TARGET spng)
  if(SPNG_FOUND)
    target_link_libraries(bench_dataset PRIVATE PkgConfig::SPNG)
    target_compile_definitions(bench_dataset PRIVATE VLCLOC_BENCH_SPNG)
  endif()
endif()
vlcloc_add_benchmark(bench_solvers)
vlcloc_add_benchmark(closed_form_accuracy)

# Accuracy tables (programs that print markdown for docs/), not timing benchmarks.
add_executable(accuracy_patent accuracy_patent.cpp)
target_link_libraries(accuracy_patent PRIVATE vlcloc::core)
target_include_directories(accuracy_patent PRIVATE ${PROJECT_SOURCE_DIR}/tests)
vlcloc_set_warnings(accuracy_patent)

# The refinement: speed (both backends; the Ceres cases are skipped in a build without
# Ceres), and accuracy against the closed form and the Cramer-Rao bound.
vlcloc_add_benchmark(bench_refinement vlcloc::refine)
add_executable(accuracy_refinement accuracy_refinement.cpp)
target_link_libraries(accuracy_refinement PRIVATE vlcloc::refine)
target_include_directories(accuracy_refinement PRIVATE ${PROJECT_SOURCE_DIR}/tests)
vlcloc_set_warnings(accuracy_refinement)
add_executable(refinement_starts refinement_starts.cpp)
target_link_libraries(refinement_starts PRIVATE vlcloc::refine)
target_include_directories(refinement_starts PRIVATE ${PROJECT_SOURCE_DIR}/tests)
vlcloc_set_warnings(refinement_starts)

# Load test (docs/robustness.md): repeated multi-threaded replay, output hashes and RSS.
add_executable(load_replay load_replay.cpp)
target_link_libraries(load_replay PRIVATE vlcloc::localizer)
vlcloc_set_warnings(load_replay)
