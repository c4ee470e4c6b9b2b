# render/vdb: blobcast_vdb, OpenVDB out behind the C interface vdb_write.h: vdb_write.cpp
# (libopenvdb, the top-level CMakeLists.txt finds it) or, without it, vdb_none.c.
if(BLOBCAST_VDB_BUILT)
  add_library(blobcast_vdb STATIC vdb_write.cpp)
  target_include_directories(blobcast_vdb SYSTEM PRIVATE ${BC_OPENVDB_INCLUDE})
  target_link_libraries(blobcast_vdb PRIVATE ${BC_OPENVDB_LIB} ${BC_TBB_LIB})
  if(BC_IMATH_LIB)
    target_link_libraries(blobcast_vdb PRIVATE ${BC_IMATH_LIB})
  endif()
else()
  add_library(blobcast_vdb STATIC vdb_none.c)
endif()
target_include_directories(blobcast_vdb PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
