# tests/raycast.cmake: tests of the GL ray caster (blobcast_raycast), headless EGL.
if(TARGET blobcast_raycast)
  blobcast_test(test_rc_basic SOURCES test_rc_basic.c LIBS blobcast_raycast TIMEOUT 60)
endif()
if(TARGET blobcast_raycast)
  blobcast_test(test_rc_cpuref SOURCES test_rc_cpuref.c LIBS blobcast_raycast TIMEOUT 120)
endif()
