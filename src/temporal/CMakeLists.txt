# temporal/: shutter functions, displacement interpolation and temporal weighted sums, shared by
# the shutter mode and retime's per-object shutters.
tl_add_layer(tl_temporal ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_core tl_gpu)
