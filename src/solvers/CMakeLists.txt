# solvers/: diffusion (multigrid) and guided Poisson reconstruction. The CPU solvers need only
# core/ (they are in the sanitizer build); their GLSL twins live in solvers/gpu/.
tl_add_layer(tl_solvers ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_core Eigen3::Eigen EXCLUDE gpu)
if(NOT TL_CORE_ONLY)
  tl_add_layer(tl_solvers_gpu ${CMAKE_CURRENT_SOURCE_DIR}/gpu DEPS tl_solvers tl_gpu)
endif()
