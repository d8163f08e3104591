# Every ```cpp block of README.md is compiled here: readme_block_<N> (an executable
# linked like an app), written again whenever README.md changes. A block that does
# not compile breaks the test build. The first block (one frame's pose) also runs on
# a frame vlcloc_simulate renders (test readme_cpp_block_1).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
file(READ ${PROJECT_SOURCE_DIR}/README.md _readme)
# A CMake list splits at ';' and treats '[' ']' specially: stand-ins until each block is cut out.
string(REPLACE ";" "@SEMICOLON@" _readme "${_readme}")
string(REPLACE "[" "@LBRACKET@" _readme "${_readme}")
string(REPLACE "]" "@RBRACKET@" _readme "${_readme}")
string(REGEX MATCHALL "```cpp\n[^`]*```" _blocks "${_readme}")
list(LENGTH _blocks _n)
if(_n EQUAL 0)
  message(FATAL_ERROR "README.md has no ```cpp block: tests/readme/CMakeLists.txt compiles them")
endif()
set(_i 0)
foreach(_block IN LISTS _blocks)
  math(EXPR _i "${_i} + 1")
  string(REGEX REPLACE "^```cpp\n" "" _code "${_block}")
  string(REGEX REPLACE "```$" "" _code "${_code}")
  string(REPLACE "@SEMICOLON@" ";" _code "${_code}")
  string(REPLACE "@LBRACKET@" "[" _code "${_code}")
  string(REPLACE "@RBRACKET@" "]" _code "${_code}")
  set(_src ${CMAKE_CURRENT_BINARY_DIR}/readme_block_${_i}.cpp)
  file(CONFIGURE OUTPUT ${_src} CONTENT "// Generated from README.md's ```cpp block ${_i}.\n${_code}" @ONLY)
  add_executable(readme_block_${_i} ${_src})
  target_link_libraries(readme_block_${_i} PRIVATE vlcloc::vlcloc)
  vlcloc_set_warnings(readme_block_${_i})
endforeach()

if(VLCLOC_BUILD_APPS)
  add_test(NAME readme_cpp_block_1
    COMMAND ${CMAKE_COMMAND}
      -DSIMULATE=$<TARGET_FILE:vlcloc_simulate> -DBLOCK=$<TARGET_FILE:readme_block_1>
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/readme_block_1_work
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_block.cmake)
endif()
