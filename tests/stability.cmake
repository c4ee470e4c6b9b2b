# tests/stability.cmake: where the methods fail: hard cases rendered by every solver of the
# GL ray caster against the CPU reference (headless EGL; skips only without any GL context).
if(TARGET blobcast_raycast)
  blobcast_test(test_stability SOURCES test_stability.c LIBS blobcast_raycast TIMEOUT 120)
endif()
