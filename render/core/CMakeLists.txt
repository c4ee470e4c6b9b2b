# render/core: blobcast_render_core, the non-GL core of the renderers: the node set and
# camera, double-precision field evaluation with a cell list, the exact CPU reference ray
# caster and accuracy metrics. Nothing here may include GL.
pkg_check_modules(RC_CORE_PNG REQUIRED IMPORTED_TARGET libpng)

add_library(blobcast_render_core STATIC
  nodeset.c
  nodeset_file.c
  list_budget.c  # the exact term lists' size, before they are built
  camera.c
  field.c
  cpuref.c
  metrics.c
  levelset.c   # the field as a narrow-band level set (--vdb-out)
)
target_include_directories(blobcast_render_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_render_core PUBLIC blobcast_common PkgConfig::RC_CORE_PNG m
  Threads::Threads)
