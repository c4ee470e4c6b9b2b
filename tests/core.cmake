# tests/core.cmake: tests of the non-GL render core (blobcast_render_core).
blobcast_test(test_core_camera SOURCES test_core_camera.c LIBS blobcast_render_core TIMEOUT 30)
blobcast_test(test_core_field SOURCES test_core_field.c LIBS blobcast_render_core TIMEOUT 60)
blobcast_test(test_core_cpuref SOURCES test_core_cpuref.c LIBS blobcast_render_core TIMEOUT 60)
blobcast_test(test_core_image SOURCES test_core_image.c LIBS blobcast_render_core TIMEOUT 30)
blobcast_test(test_core_scene SOURCES test_core_scene.c LIBS blobcast_render_core TIMEOUT 30)
blobcast_test(test_core_mcubes SOURCES test_core_mcubes.c LIBS blobcast_render_core TIMEOUT 60)
