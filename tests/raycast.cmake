# tests/raycast.cmake: tests of the GL ray caster (blobcast_raycast), headless EGL; each skips
# (77) only where no GL context can be made.
if(TARGET blobcast_raycast)
  blobcast_test(test_rc_basic SOURCES test_rc_basic.c LIBS blobcast_raycast TIMEOUT 60)
  blobcast_test(test_rc_cpuref SOURCES test_rc_cpuref.c LIBS blobcast_raycast TIMEOUT 120)
endif()
