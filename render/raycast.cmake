# render/raycast.cmake: blobcast_raycast, the GL ray caster of node-based implicits
# (raycast.h), with the GLSL of shaders/ embedded at build time into a generated C file.
set(RC_SHADER_DIR ${CMAKE_SOURCE_DIR}/shaders)
set(RC_SHADER_FILES rc_box.vert rc_full.vert rc_cast.frag)
set(RC_SHADER_DEPS "")
foreach(f ${RC_SHADER_FILES})
  list(APPEND RC_SHADER_DEPS ${RC_SHADER_DIR}/${f})
endforeach()
set(RC_SHADER_C ${CMAKE_BINARY_DIR}/generated/rc_shaders.c)
string(REPLACE ";" "," RC_SHADER_FILES_ARG "${RC_SHADER_FILES}")
add_custom_command(OUTPUT ${RC_SHADER_C}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated
  COMMAND ${CMAKE_COMMAND} -DOUT=${RC_SHADER_C} -DSRC_DIR=${RC_SHADER_DIR}
          "-DFILES=${RC_SHADER_FILES_ARG}" -P ${RC_SHADER_DIR}/embed_shaders.cmake
  DEPENDS ${RC_SHADER_DEPS} ${RC_SHADER_DIR}/embed_shaders.cmake
  COMMENT "Embedding ray caster shaders"
  VERBATIM)

if(TARGET blobcast_gl)
  add_library(blobcast_raycast STATIC
    ${CMAKE_CURRENT_LIST_DIR}/raycast.c
    ${CMAKE_CURRENT_LIST_DIR}/rc_lists.c
    ${CMAKE_CURRENT_LIST_DIR}/rc_cull.c
    ${CMAKE_CURRENT_LIST_DIR}/rc_ambient.c
    ${RC_SHADER_C}
  )
  target_include_directories(blobcast_raycast PUBLIC ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(blobcast_raycast PUBLIC blobcast_render_core blobcast_gl
    PkgConfig::BC_EPOXY m)
endif()
