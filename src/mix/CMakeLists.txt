# mix/: the foundation's own render mode, a sliding weighted mix of a clip's frames.
tl_add_layer(tl_mix ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_core tl_gpu)
