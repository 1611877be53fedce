# lightpaint/: the light painting mode (capture preparation, relighting, strokes).
find_package(CGAL REQUIRED)
tl_add_layer(tl_lightpaint ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_solvers tl_solvers_gpu tl_vision tl_gpu tl_core CGAL::CGAL PkgConfig::ZSTD)
