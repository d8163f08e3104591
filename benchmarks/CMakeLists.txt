find_package(benchmark REQUIRED)

function(vlcloc_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vlcloc::vlcloc benchmark::benchmark ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  vlcloc_set_warnings(${name})
endfunction()
vlcloc_add_benchmark(bench_simulator)
