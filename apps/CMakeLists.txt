function(vlcloc_add_app name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vlcloc::vlcloc ${ARGN})
  vlcloc_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

vlcloc_add_app(vlcloc_demo)
vlcloc_add_app(vlcloc_simulate)
