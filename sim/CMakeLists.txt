# sim: see the .cmake fragments beside this file.
file(GLOB fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT fragments)
foreach(f ${fragments})
  include(${f})
endforeach()
