# Dumps (recordings): common/dump.c in blobcast_common; CRC-32 from zlib, already linked.
target_sources(blobcast_common PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/dump.c)
