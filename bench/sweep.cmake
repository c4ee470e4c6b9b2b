# bench/sweep.cmake: blobcast-bench, the speed-against-accuracy sweep (bench/sweep.h): every
# ray caster configuration and the marching-cubes baseline against the CPU reference.
if(TARGET blobcast_raycast)
  add_executable(blobcast-bench
    ${CMAKE_CURRENT_LIST_DIR}/sweep_main.c
    ${CMAKE_CURRENT_LIST_DIR}/sweep_configs.c
    ${CMAKE_CURRENT_LIST_DIR}/sweep_measure.c
    ${CMAKE_CURRENT_LIST_DIR}/sweep_report.c
    ${CMAKE_CURRENT_LIST_DIR}/sweep_plot.c
  )
  target_compile_definitions(blobcast-bench PRIVATE
    SW_SCENE_DIR="${CMAKE_CURRENT_LIST_DIR}/scenes")
  target_link_libraries(blobcast-bench PRIVATE blobcast_raycast)
endif()
