# render/: the renderers, one folder per layer, each building one library:
#   core/     blobcast_render_core  nodes, camera, field, CPU reference, images, metrics (no GL)
#   mesh/     blobcast_render_mesh  marching cubes, meshes and their rasterizer (no GL)
#   gl/       blobcast_gl           GL loader header and the EGL/GLFW/OSMesa contexts
#   raycast/  blobcast_raycast      the GL ray caster, its lists, culling and ambient grid
#   vdb/      blobcast_vdb          OpenVDB out (the one C++ file), optional
#   view/     blobcast_view         the viewer program blobcast-view (main apart)
# Listed in dependency order for the reader; the build does not depend on it (CMake resolves
# targets once every folder is read: the link and compile lines are the same in any order).
add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(gl)
add_subdirectory(raycast)
add_subdirectory(vdb)
add_subdirectory(view)
