# The shared-memory ring: one executable per feature (ring.h, ring_layout.h).
foreach(t names torn kill stopped_reader corrupt)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/test_ring_${t}.c)
    blobcast_test(test_ring_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ring_${t}.c
      LIBS blobcast_common TIMEOUT 60)
  endif()
endforeach()
