# render/mesh: blobcast_render_mesh, the marching-cubes baseline: extraction of the field's
# iso-surface on a grid, the mesh type and a CPU rasterizer that measures it against the
# CPU reference. No GL.
add_library(blobcast_render_mesh STATIC
  mcubes.c
  mesh.c
  mesh_raster.c
)
target_include_directories(blobcast_render_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_render_mesh PUBLIC blobcast_render_core)
