# Frames, dumps and the blobcast-ring tool.
blobcast_test(test_frame SOURCES test_frame.c LIBS blobcast_common TIMEOUT 60)
blobcast_test(test_dump SOURCES test_dump.c LIBS blobcast_common TIMEOUT 120)
# Runs the built tool ($BLOBCAST_BIN/blobcast-ring): needs the ring (common/ring.c).
blobcast_test(test_ringtool SOURCES test_ringtool.c LIBS blobcast_common TIMEOUT 120)
if(TARGET blobcast-ring)
  add_dependencies(test_ringtool blobcast-ring)
endif()
