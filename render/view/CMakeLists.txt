# render/view: the viewer. Its library (option parsing, sources, orbit camera, output, the
# run loop, --mesh-out) is built twice: blobcast_view against libepoxy and EGL/GLFW, and
# blobcast_view_osmesa against libOSMesa's own entry points; view_main.c alone makes the
# programs blobcast-view and blobcast-view-osmesa (`blobcast-view --backend osmesa` execs
# the second).
# PNG/PFM files (libpng through blobcast_render_core), no GL: also for the tests.
add_library(blobcast_view_image STATIC view_image.c)
target_include_directories(blobcast_view_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_view_image PUBLIC blobcast_render_core)

set(BC_VIEW_SOURCES
  view_args.c
  view_source.c
  view_source_open.c
  view_prefetch.c
  view_limits.c
  view_camera.c
  view_orbit.c
  view_output.c
  view_run.c
  view_guard.c
  view_live.c
  view_mesh.c
  view_video.c
  view_vdb.c
)

add_library(blobcast_view STATIC ${BC_VIEW_SOURCES})
target_include_directories(blobcast_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_view PUBLIC blobcast_view_image blobcast_raycast blobcast_render_mesh blobcast_gl
  blobcast_render_core blobcast_vdb blobcast_common)
add_executable(blobcast-view view_main.c)
target_link_libraries(blobcast-view PRIVATE blobcast_view)

add_library(blobcast_view_osmesa STATIC ${BC_VIEW_SOURCES})
target_include_directories(blobcast_view_osmesa PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_view_osmesa PUBLIC blobcast_view_image blobcast_raycast_osmesa blobcast_render_mesh
  blobcast_gl_osmesa blobcast_render_core blobcast_vdb blobcast_common)
add_executable(blobcast-view-osmesa view_main.c)
target_link_libraries(blobcast-view-osmesa PRIVATE blobcast_view_osmesa)
add_dependencies(blobcast-view blobcast-view-osmesa)
