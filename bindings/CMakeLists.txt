# vlcloc._core: the pybind11 module. Built by `pip install .` (scikit-build-core,
# pybind11 from PyPI) and by -DVLCLOC_BUILD_PYTHON=ON (Debian's pybind11 2.10).
# FindPython first, so that pybind11 2.10 and 3.x both use the same interpreter.
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  # pybind11 from pip without its CMake entry point: ask the package where it is.
  execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
                  OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(pybind11 2.10 CONFIG REQUIRED HINTS ${_pybind11_dir})
endif()

# One file per header (bind.hpp: the shared helpers); compiled as two unity
# translation units, since every file instantiates the same pybind11 templates.
pybind11_add_module(_core MODULE
  core_module.cpp
  camera.cpp
  pose.cpp
  conic.cpp
  attitude.cpp
  led_map.cpp
  observation.cpp
  motion.cpp
  solvers.cpp
  refinement.cpp
  crlb.cpp
  decoder.cpp
  simulator.cpp
  dataset.cpp
  localizer.cpp
  replay.cpp
  media.cpp
  survey.cpp)
set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
if(VLCLOC_PYTHON_TIMING)
  # Benchmark builds only: pip install . -C cmake.define.VLCLOC_PYTHON_TIMING=ON
  target_sources(_core PRIVATE timing.cpp)
  target_compile_definitions(_core PRIVATE VLCLOC_PYTHON_TIMING)
endif()
target_link_libraries(_core PRIVATE vlcloc::localizer vlcloc::survey)
target_compile_features(_core PRIVATE cxx_std_17)
vlcloc_set_warnings(_core)

if(SKBUILD)
  # The wheel: python/vlcloc is the package (pyproject's wheel.packages), _core goes into it.
  install(TARGETS _core LIBRARY DESTINATION vlcloc COMPONENT python)
else()
  # Normal build: BUILD/python/vlcloc is an importable package (the pure-Python
  # files copied next to the module), so PYTHONPATH=BUILD/python runs the tests.
  set(_pkg ${PROJECT_BINARY_DIR}/python/vlcloc)
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg})
  file(GLOB _py_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/vlcloc/*.py
       ${PROJECT_SOURCE_DIR}/python/vlcloc/*.pyi ${PROJECT_SOURCE_DIR}/python/vlcloc/py.typed)
  foreach(_f IN LISTS _py_files)
    get_filename_component(_n ${_f} NAME)
    configure_file(${_f} ${_pkg}/${_n} COPYONLY)
  endforeach()
  if(VLCLOC_BUILD_TESTS)
    add_test(NAME python_tests
      COMMAND ${Python_EXECUTABLE} -m pytest -q ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python_tests PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
  endif()
endif()
