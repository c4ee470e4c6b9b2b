# render/core.cmake: blobcast_render_core, the non-GL core of the renderers: scene and camera,
# double-precision field evaluation with a cell list, the exact CPU reference ray caster,
# PNG/PFM image I/O, accuracy metrics and marching cubes. No GL here.
pkg_check_modules(RC_CORE_PNG REQUIRED IMPORTED_TARGET libpng)

add_library(blobcast_render_core STATIC
  ${CMAKE_CURRENT_LIST_DIR}/scene.c
  ${CMAKE_CURRENT_LIST_DIR}/camera.c
  ${CMAKE_CURRENT_LIST_DIR}/field.c
  ${CMAKE_CURRENT_LIST_DIR}/cpuref.c
  ${CMAKE_CURRENT_LIST_DIR}/image.c
  ${CMAKE_CURRENT_LIST_DIR}/metrics.c
  ${CMAKE_CURRENT_LIST_DIR}/mcubes.c
  ${CMAKE_CURRENT_LIST_DIR}/mesh.c
  ${CMAKE_CURRENT_LIST_DIR}/mesh_raster.c
)
target_include_directories(blobcast_render_core PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(blobcast_render_core PUBLIC blobcast_common PkgConfig::RC_CORE_PNG m
  Threads::Threads)
