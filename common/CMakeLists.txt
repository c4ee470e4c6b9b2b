# common/: the frame contract, the ring, dumps, and the ring tool.
add_library(blobcast_common STATIC
  xalloc.c
  frame.c
  cli.c
)
target_include_directories(blobcast_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_common PUBLIC ZLIB::ZLIB Threads::Threads m)

# Further pieces (ring, dump, tool) add themselves in common/*.cmake fragments.
file(GLOB fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT fragments)
foreach(f ${fragments})
  include(${f})
endforeach()
