# blobcast-ring: the ring and dump tool (common/ringtool/: main.c dispatches, one file per
# subcommand or shared concept).
add_executable(blobcast-ring
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/main.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/util.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/watch.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/info.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/synth.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/record.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/replay.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/export.c
  ${CMAKE_CURRENT_SOURCE_DIR}/ringtool/cat.c
)
target_link_libraries(blobcast-ring PRIVATE blobcast_common)
