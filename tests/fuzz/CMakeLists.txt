# Fuzz targets (docs/robustness.md). Each fuzz_<name>.cpp defines
# LLVMFuzzerTestOneInput and is built twice:
#  - fuzz_<name>: a libFuzzer binary (VLCLOC_BUILD_FUZZERS, clang; the library is
#    compiled with coverage instrumentation too), run by scripts/fuzz.sh;
#  - fuzz_<name>_replay: a plain program that runs the target on the seed corpus
#    corpus/<name>/ and the crash reproducers regressions/<name>/ (ctest, every build).
set(VLCLOC_FUZZ_TARGETS camera_yaml leds_yaml dataset_csv decoder_image decoder_raw png_read)

if(VLCLOC_BUILD_FUZZERS)
  foreach(lib vlcloc vlcloc_localizer)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

foreach(name ${VLCLOC_FUZZ_TARGETS})
  set(libs vlcloc::core)
  if(name MATCHES "^decoder_|^png_")
    list(APPEND libs ${OpenCV_LIBS})
  endif()
  if(VLCLOC_BUILD_FUZZERS)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    vlcloc_set_warnings(fuzz_${name})
  endif()
  if(VLCLOC_BUILD_TESTS)
    add_executable(fuzz_${name}_replay fuzz_${name}.cpp replay_main.cpp)
    target_link_libraries(fuzz_${name}_replay PRIVATE ${libs})
    vlcloc_set_warnings(fuzz_${name}_replay)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_corpus_${name} COMMAND fuzz_${name}_replay ${inputs})
  endif()
endforeach()

