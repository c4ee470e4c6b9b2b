# libFuzzer targets (clang only), built when BLOBCAST_FUZZ=ON:
#   CC=clang cmake -S . -B build-fuzz -DBLOBCAST_FUZZ=ON -DBLOBCAST_NATIVE=OFF
#   cmake --build build-fuzz --target fuzz_dump fuzz_frame
#   mkdir -p /tmp/corpus && build-fuzz/bin/fuzz_dump -max_total_time=60 /tmp/corpus tests/fuzz_corpus/dump
# (new inputs go into the first directory; the committed seeds come from fuzz_seed).
# The code under test is compiled into each target (not linked from blobcast_common) so
# that libFuzzer's coverage instrumentation reaches it.
if(BLOBCAST_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BLOBCAST_FUZZ needs clang: configure with CC=clang")
  endif()
  set(fuzz_common ${CMAKE_SOURCE_DIR}/common/xalloc.c ${CMAKE_SOURCE_DIR}/common/frame.c)
  foreach(t fuzz_frame fuzz_dump)
    set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c ${fuzz_common})
    if(t STREQUAL "fuzz_dump")
      list(APPEND srcs ${CMAKE_SOURCE_DIR}/common/dump.c)
    endif()
    add_executable(${t} ${srcs})
    target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/common)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined -g -O1)
    target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${t} PRIVATE ZLIB::ZLIB m)
  endforeach()
  # The same reader with CRC checks compiled out (DUMP_FUZZ_IGNORE_CRC), so that mutated
  # lengths, offsets and index entries reach the parsing behind the CRC.
  add_executable(fuzz_dump_nocrc ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_dump.c ${fuzz_common}
    ${CMAKE_SOURCE_DIR}/common/dump.c)
  target_compile_definitions(fuzz_dump_nocrc PRIVATE DUMP_FUZZ_IGNORE_CRC)
  target_include_directories(fuzz_dump_nocrc PRIVATE ${CMAKE_SOURCE_DIR}/common)
  target_compile_options(fuzz_dump_nocrc PRIVATE -fsanitize=fuzzer,address,undefined -g -O1)
  target_link_options(fuzz_dump_nocrc PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_dump_nocrc PRIVATE ZLIB::ZLIB m)
  # Writes the seed corpus (tests/fuzz_corpus/{dump,frame}/); its output is committed.
  add_executable(fuzz_seed ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seed.c)
  target_link_libraries(fuzz_seed PRIVATE blobcast_common)
endif()
