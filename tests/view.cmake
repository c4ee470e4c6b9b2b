# tests/view.cmake: the GL context backends and the viewer (render/gl.cmake, render/view.cmake).
if(TARGET blobcast_gl)
  blobcast_test(test_glctx SOURCES test_glctx.c LIBS blobcast_gl TIMEOUT 60)
endif()
if(TARGET blobcast_gl_osmesa)
  blobcast_test(test_glctx_osmesa SOURCES test_glctx.c LIBS blobcast_gl_osmesa TIMEOUT 60)
endif()
if(TARGET blobcast-view)
  blobcast_test(test_view_cli SOURCES test_view_cli.c
    LIBS blobcast_gl blobcast_render_core blobcast_common TIMEOUT 120)
  blobcast_test(test_view_ring SOURCES test_view_ring.c
    LIBS blobcast_gl blobcast_common TIMEOUT 120)
  add_dependencies(test_view_cli blobcast-view)
  add_dependencies(test_view_ring blobcast-view)
endif()
find_program(BC_XVFB_RUN xvfb-run)
if(TARGET blobcast_raycast AND BC_XVFB_RUN)
  blobcast_test(test_view_window SOURCES test_view_window.c
    LIBS blobcast_raycast blobcast_gl blobcast_render_core TIMEOUT 90)
endif()
