# vision/: optical flow (OpenCV DIS), frame interpolation, background motion, interactive
# segmentation (GrabCut, coarse to fine).
tl_add_layer(tl_vision ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_core tl_solvers)
