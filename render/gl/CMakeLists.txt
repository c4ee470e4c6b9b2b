# render/gl: the GL context backends (library blobcast_gl: EGL surfaceless and GLFW, GL
# through libepoxy) and their OSMesa twin (blobcast_gl_osmesa: GL straight from libOSMesa,
# no libepoxy, which aborts on an OSMesa context).
pkg_check_modules(BC_EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(BC_EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(BC_GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(BC_OSMESA REQUIRED IMPORTED_TARGET osmesa)

add_library(blobcast_gl STATIC
  glctx.c
  glctx_egl.c
  glctx_glfw.c
)
target_include_directories(blobcast_gl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blobcast_gl PUBLIC blobcast_common PkgConfig::BC_EPOXY
  PkgConfig::BC_GLFW PkgConfig::BC_EGL)

# OSMesa twin. libOSMesa exports only part of the 4.5 core entry points (the 4.5 DSA
# functions, glGetQueryObjectui64v and ~750 more are missing), so every gl* call of the
# OSMesa build goes through a pointer loaded with OSMesaGetProcAddress: at configure time
# the prototypes of <GL/glcorearb.h> become a header of "#define glX bc_glX" plus extern
# PFN pointers, and a loader filling them (gl_osmesa_gen.cmake).
find_file(BC_GLCOREARB_H GL/glcorearb.h REQUIRED)
set(BC_GL_OSMESA_GEN_DIR ${CMAKE_BINARY_DIR}/generated/gl_osmesa)
include(${CMAKE_CURRENT_SOURCE_DIR}/gl_osmesa_gen.cmake)
add_library(blobcast_gl_osmesa STATIC
  glctx.c
  glctx_osmesa.c
  ${BC_GL_OSMESA_GEN_DIR}/bc_gl_osmesa_procs.c
)
target_include_directories(blobcast_gl_osmesa PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${BC_GL_OSMESA_GEN_DIR})
target_compile_definitions(blobcast_gl_osmesa PUBLIC BLOBCAST_GL_OSMESA)
target_link_libraries(blobcast_gl_osmesa PUBLIC blobcast_common PkgConfig::BC_OSMESA)
