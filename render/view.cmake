# render/view.cmake: the viewer program blobcast-view (sorted after raycast.cmake, so the
# ray caster target exists by now), and, where libOSMesa exists, blobcast-view-osmesa: the
# same viewer and ray caster sources compiled a second time against libOSMesa's own GL
# entry points (gl.h under BLOBCAST_GL_OSMESA) instead of libepoxy, which aborts on an
# OSMesa context. `blobcast-view --backend osmesa` execs it.
set(BC_VIEW_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/view_main.c
  ${CMAKE_CURRENT_LIST_DIR}/view_args.c
  ${CMAKE_CURRENT_LIST_DIR}/view_source.c
  ${CMAKE_CURRENT_LIST_DIR}/view_orbit.c
  ${CMAKE_CURRENT_LIST_DIR}/view_output.c
  ${CMAKE_CURRENT_LIST_DIR}/view_run.c
  ${CMAKE_CURRENT_LIST_DIR}/view_mesh.c
)
# --mesh-out needs marching cubes in blobcast_render_core.
set(BC_VIEW_DEFS "")
if(TARGET blobcast_render_core)
  get_target_property(bc_core_sources blobcast_render_core SOURCES)
  list(FILTER bc_core_sources INCLUDE REGEX "mcubes\\.c$")
  if(bc_core_sources AND EXISTS ${CMAKE_CURRENT_LIST_DIR}/mcubes.h)
    list(APPEND BC_VIEW_DEFS BLOBCAST_HAVE_MCUBES)
  endif()
endif()

if(TARGET blobcast_raycast AND TARGET blobcast_render_core AND TARGET blobcast_gl)
  add_executable(blobcast-view ${BC_VIEW_SOURCES})
  target_compile_definitions(blobcast-view PRIVATE ${BC_VIEW_DEFS})
  target_link_libraries(blobcast-view PRIVATE blobcast_raycast blobcast_gl
    blobcast_render_core blobcast_common)

  if(TARGET blobcast_gl_osmesa)
    # The ray caster's own sources (and its generated shader file), built again.
    # (Its own include directories and definitions too; what it links is replaced: the
    # OSMesa twin of blobcast_gl instead of blobcast_gl and libepoxy.)
    get_target_property(bc_rc_sources blobcast_raycast SOURCES)
    get_target_property(bc_rc_incs blobcast_raycast INCLUDE_DIRECTORIES)
    get_target_property(bc_rc_defs blobcast_raycast COMPILE_DEFINITIONS)
    add_library(blobcast_raycast_osmesa STATIC ${bc_rc_sources})
    target_include_directories(blobcast_raycast_osmesa PUBLIC ${CMAKE_CURRENT_LIST_DIR})
    if(bc_rc_incs)
      target_include_directories(blobcast_raycast_osmesa PRIVATE ${bc_rc_incs})
    endif()
    if(bc_rc_defs)
      target_compile_definitions(blobcast_raycast_osmesa PRIVATE ${bc_rc_defs})
    endif()
    target_link_libraries(blobcast_raycast_osmesa PUBLIC blobcast_render_core
      blobcast_gl_osmesa m)
    # The generated shader source has one rule: let blobcast_raycast run it first.
    add_dependencies(blobcast_raycast_osmesa blobcast_raycast)

    add_executable(blobcast-view-osmesa ${BC_VIEW_SOURCES})
    target_compile_definitions(blobcast-view-osmesa PRIVATE ${BC_VIEW_DEFS})
    target_link_libraries(blobcast-view-osmesa PRIVATE blobcast_raycast_osmesa
      blobcast_gl_osmesa blobcast_render_core blobcast_common)
    add_dependencies(blobcast-view blobcast-view-osmesa)
  endif()
endif()
