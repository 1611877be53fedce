# retime/: the retime mode (object masks through a clip, time maps, mismatches and fills).
tl_add_layer(tl_retime ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_temporal tl_solvers tl_solvers_gpu tl_vision tl_gpu tl_core PkgConfig::ZSTD)
