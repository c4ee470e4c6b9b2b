# Each area registers its tests in its own fragment, tests/<area>.cmake.
# blobcast_test(NAME SOURCES... LIBS ...) builds tests/NAME and registers it with ctest;
# exit 0 pass, 1 fail, 77 skip.
function(blobcast_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;ARGS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name} ${T_ARGS})
  set(tmo 300)
  if(T_TIMEOUT)
    set(tmo ${T_TIMEOUT})
  endif()
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${tmo}
    ENVIRONMENT "BLOBCAST_BIN=${CMAKE_BINARY_DIR}/bin;BLOBCAST_SRC=${CMAKE_SOURCE_DIR}")
endfunction()

file(GLOB area_fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT area_fragments)
foreach(f ${area_fragments})
  include(${f})
endforeach()
