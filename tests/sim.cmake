# Simulator tests (sim/): each small enough to run in seconds on two cores.
if(TARGET blobcast_sim)
  blobcast_test(test_sim_kernels SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_kernels.c
    LIBS blobcast_sim TIMEOUT 60)
endif()
if(TARGET blobcast_sim)
  blobcast_test(test_sim_neighbors SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_neighbors.c
    LIBS blobcast_sim TIMEOUT 60)
endif()
if(TARGET blobcast_sim)
  blobcast_test(test_sim_scene SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_scene.c
    LIBS blobcast_sim TIMEOUT 60)
endif()
if(TARGET blobcast_sim)
  blobcast_test(test_sim_hydrostatic SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_hydrostatic.c
    LIBS blobcast_sim TIMEOUT 120)
endif()
if(TARGET blobcast_sim)
  blobcast_test(test_sim_dambreak SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_dambreak.c
    LIBS blobcast_sim TIMEOUT 120)
endif()
if(TARGET blobcast_sim)
  blobcast_test(test_sim_determinism SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_determinism.c
    LIBS blobcast_sim TIMEOUT 120)
  blobcast_test(test_sim_conservation SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_conservation.c
    LIBS blobcast_sim TIMEOUT 120)
endif()
# The stability test records into a dump through the program's publisher: it needs the ring
# and the dump in blobcast_common.
if(TARGET blobcast_sim AND EXISTS ${CMAKE_SOURCE_DIR}/common/ring.cmake
   AND EXISTS ${CMAKE_SOURCE_DIR}/common/dump.cmake AND EXISTS ${CMAKE_SOURCE_DIR}/sim/publish.c)
  blobcast_test(test_sim_stability SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_stability.c
    ${CMAKE_SOURCE_DIR}/sim/publish.c LIBS blobcast_sim blobcast_common TIMEOUT 120)
endif()
if(TARGET blobcast-sim)
  blobcast_test(test_sim_program SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_program.c
    LIBS blobcast_common TIMEOUT 60)
  add_dependencies(test_sim_program blobcast-sim)
endif()
