# bench/: Google Benchmark programs, one per *_bench.cpp, built only with -DTL_BUILD_BENCH=ON
# (never by the test command). Run them with nothing else busy on the machine.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tl_core tl_gpu tl_solvers tl_solvers_gpu tl_vision
    tl_temporal tl_shutter tl_motionblur tl_lightpaint tl_retime benchmark::benchmark)
  target_precompile_headers(${name} REUSE_FROM tl_core)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
