# sim/: the SPH simulator. Library blobcast_sim (physics, neighbours, scenes, frames) for the
# program, the tests and the benchmark; executable blobcast-sim once the ring and dump exist.

find_library(BLOBCAST_FLANN_LIB flann)
find_path(BLOBCAST_FLANN_INCLUDE flann/flann.h)
pkg_check_modules(BLOBCAST_CJSON libcjson)

# The built-in scenes are the files in sim/scenes/, embedded at configure time: one source of
# truth (the files), no table to drift from them.
file(GLOB BLOBCAST_SCENE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.json)
list(SORT BLOBCAST_SCENE_FILES)
set(scene_c "/* generated from the JSON files in sim/scenes by sim/sim.cmake: do not edit */\n")
string(APPEND scene_c "#include \"scene.h\"\n")
set(scene_table "")
set(scene_i 0)
foreach(f ${BLOBCAST_SCENE_FILES})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
  get_filename_component(sname ${f} NAME_WE)
  file(READ ${f} hex HEX)
  string(LENGTH "${hex}" hexlen)
  math(EXPR nbytes "${hexlen} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(APPEND scene_c "static const unsigned char scene_${scene_i}[] = {${bytes}0x00};\n")
  string(APPEND scene_table "    {\"${sname}\", (const char *)scene_${scene_i}, ${nbytes}},\n")
  math(EXPR scene_i "${scene_i} + 1")
endforeach()
string(APPEND scene_c "const sph_scene_embedded sph_scene_builtins[] = {\n${scene_table}    {0, 0, 0},\n};\n")
set(scene_c_path ${CMAKE_CURRENT_BINARY_DIR}/scenes_embedded.c)
if(EXISTS ${scene_c_path})
  file(READ ${scene_c_path} scene_c_old)
else()
  set(scene_c_old "")
endif()
if(NOT scene_c_old STREQUAL scene_c)
  file(WRITE ${scene_c_path} "${scene_c}")
endif()

if(BLOBCAST_FLANN_LIB AND BLOBCAST_FLANN_INCLUDE AND BLOBCAST_CJSON_FOUND)
  add_library(blobcast_sim STATIC
    ${CMAKE_CURRENT_SOURCE_DIR}/kernels.c
    ${CMAKE_CURRENT_SOURCE_DIR}/pool.c
    ${CMAKE_CURRENT_SOURCE_DIR}/neighbors.c
    ${CMAKE_CURRENT_SOURCE_DIR}/neighbors_flann.c
    ${CMAKE_CURRENT_SOURCE_DIR}/neighbors_grid.c
    ${CMAKE_CURRENT_SOURCE_DIR}/sph.c
    ${CMAKE_CURRENT_SOURCE_DIR}/collide.c
    ${CMAKE_CURRENT_SOURCE_DIR}/timestep.c
    ${CMAKE_CURRENT_SOURCE_DIR}/scene.c
    ${CMAKE_CURRENT_SOURCE_DIR}/scene_locate.c
    ${CMAKE_CURRENT_SOURCE_DIR}/frame_fill.c
    ${scene_c_path}
  )
  target_include_directories(blobcast_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
    PRIVATE ${BLOBCAST_FLANN_INCLUDE} ${BLOBCAST_CJSON_INCLUDE_DIRS})
  # -lflann alone: `pkg-config --libs flann` drags in hdf5 and MPI.
  target_link_libraries(blobcast_sim PUBLIC blobcast_common ${BLOBCAST_FLANN_LIB}
    ${BLOBCAST_CJSON_LINK_LIBRARIES} Threads::Threads m)

  # The program needs the ring and the dump; they are written in parallel, so the target
  # appears once both sources exist (re-run cmake then).
  # (the ring's and the dump's fragments add their sources to blobcast_common).
  if(EXISTS ${CMAKE_SOURCE_DIR}/common/ring.cmake AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
    if(EXISTS ${CMAKE_SOURCE_DIR}/common/dump.cmake AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/publish.c)
      add_executable(blobcast-sim ${CMAKE_CURRENT_SOURCE_DIR}/main.c
        ${CMAKE_CURRENT_SOURCE_DIR}/publish.c)
      target_link_libraries(blobcast-sim PRIVATE blobcast_sim blobcast_common)
    endif()
  endif()
else()
  message(WARNING "blobcast_sim not built: needs libflann-dev and libcjson-dev")
endif()
