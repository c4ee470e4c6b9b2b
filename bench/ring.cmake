# blobcast-bench-ring: ring publish/read cost vs memcpy (not a test; see bench/results/).
add_executable(blobcast-bench-ring ${CMAKE_CURRENT_LIST_DIR}/bench_ring.c)
target_link_libraries(blobcast-bench-ring PRIVATE blobcast_common)
