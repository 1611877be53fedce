# motionblur/: the motion blur mode (one photo, layered objects, occlusion-correct blur).
tl_add_layer(tl_motionblur ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_solvers tl_solvers_gpu tl_vision tl_gpu tl_core)
