# vlcloc_apps: every app, nothing else (scripts/example.sh builds it with the
# `apps` build preset, so a first run does not wait for the test suite).
add_custom_target(vlcloc_apps)
function(vlcloc_add_app name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vlcloc::core ${ARGN})
  vlcloc_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  add_dependencies(vlcloc_apps ${name})
endfunction()

vlcloc_add_app(vlcloc_demo)
vlcloc_add_app(vlcloc_simulate)
vlcloc_add_app(vlcloc_decode)
vlcloc_add_app(vlcloc_replay vlcloc::localizer)
vlcloc_add_app(vlcloc_convert)
vlcloc_add_app(vlcloc_survey vlcloc::survey)
