# The shared-memory ring (ring.h): protocol in ring.c, segments in ring_shm.c.
target_sources(blobcast_common PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ring.c
  ${CMAKE_CURRENT_LIST_DIR}/ring_shm.c
)
# shm_open lives in libc since glibc 2.34; librt stays for older systems.
find_library(BLOBCAST_LIBRT rt)
if(BLOBCAST_LIBRT)
  target_link_libraries(blobcast_common PUBLIC ${BLOBCAST_LIBRT})
endif()
