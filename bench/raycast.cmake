# bench/raycast.cmake: blobcast-bench-raycast, ms per frame of every ray caster mode.
if(TARGET blobcast_raycast)
  add_executable(blobcast-bench-raycast ${CMAKE_CURRENT_LIST_DIR}/bench_raycast.c)
  target_include_directories(blobcast-bench-raycast PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(blobcast-bench-raycast PRIVATE blobcast_raycast)
endif()
