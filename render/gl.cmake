# render/gl.cmake: the GL context backends (library blobcast_gl) and, where libOSMesa
# exists, their OSMesa twin (blobcast_gl_osmesa: GL straight from libOSMesa, no libepoxy).
# The viewer executables are defined in render/view.cmake (sorted after raycast.cmake).
pkg_check_modules(BC_EPOXY IMPORTED_TARGET epoxy)
pkg_check_modules(BC_EGL IMPORTED_TARGET egl)
pkg_check_modules(BC_GLFW IMPORTED_TARGET glfw3)
pkg_check_modules(BC_OSMESA IMPORTED_TARGET osmesa)
find_package(PNG)

if(BC_EPOXY_FOUND AND BC_EGL_FOUND AND BC_GLFW_FOUND)
  add_library(blobcast_gl STATIC
    ${CMAKE_CURRENT_LIST_DIR}/glctx.c
    ${CMAKE_CURRENT_LIST_DIR}/glctx_egl.c
    ${CMAKE_CURRENT_LIST_DIR}/glctx_glfw.c
  )
  target_include_directories(blobcast_gl PUBLIC ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(blobcast_gl PUBLIC blobcast_common PkgConfig::BC_EPOXY
    PkgConfig::BC_GLFW PkgConfig::BC_EGL)
else()
  message(STATUS "blobcast: epoxy, egl or glfw3 missing: no GL targets")
endif()

# OSMesa twin. libOSMesa exports only part of the 4.5 core entry points (the 4.5 DSA
# functions, glGetQueryObjectui64v and ~750 more are missing), so every gl* call of the
# OSMesa build goes through a pointer loaded with OSMesaGetProcAddress: at configure time
# the prototypes of <GL/glcorearb.h> become a header of "#define glX bc_glX" plus extern
# PFN pointers, and a loader filling them (render/gl_osmesa_gen.cmake).
find_file(BC_GLCOREARB_H GL/glcorearb.h)
if(BC_OSMESA_FOUND AND BC_GLCOREARB_H)
  set(BC_GL_OSMESA_GEN_DIR ${CMAKE_BINARY_DIR}/generated/gl_osmesa)
  include(${CMAKE_CURRENT_LIST_DIR}/gl_osmesa_gen.cmake)
  add_library(blobcast_gl_osmesa STATIC
    ${CMAKE_CURRENT_LIST_DIR}/glctx.c
    ${CMAKE_CURRENT_LIST_DIR}/glctx_osmesa.c
    ${BC_GL_OSMESA_GEN_DIR}/bc_gl_osmesa_procs.c
  )
  target_include_directories(blobcast_gl_osmesa PUBLIC ${CMAKE_CURRENT_LIST_DIR}
    ${BC_GL_OSMESA_GEN_DIR})
  target_compile_definitions(blobcast_gl_osmesa PUBLIC BLOBCAST_GL_OSMESA)
  target_link_libraries(blobcast_gl_osmesa PUBLIC blobcast_common PkgConfig::BC_OSMESA)
endif()
