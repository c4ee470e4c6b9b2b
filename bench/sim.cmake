# blobcast-bench-sim: simulator speed (FLANN vs grid, skin, phases) and the EOS comparison.
# Not a test; run it by hand: build-X/bin/blobcast-bench-sim --out bench/results/sim-....csv
if(TARGET blobcast_sim)
  add_executable(blobcast-bench-sim ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim.c)
  target_link_libraries(blobcast-bench-sim PRIVATE blobcast_sim)
endif()
