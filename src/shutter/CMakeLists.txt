# shutter/: the shutter mode (per-pixel shutter functions over a fully exposed clip).
tl_add_layer(tl_shutter ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_temporal tl_solvers tl_solvers_gpu tl_vision tl_gpu tl_core)
