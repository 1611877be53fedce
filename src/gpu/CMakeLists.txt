# gpu/: the Context interface, the OSMesa and GLFW providers, RAII GL objects, compute programs
# and the GPU twins of core passes. The GL loader is generated at build time by glad 2 (offline,
# from its bundled gl.xml) and filled by the current provider's getProcAddress.
find_program(TL_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
  COMMAND ${TL_SYSTEM_PYTHON} -m glad --quiet --reproducible --api gl:core=4.5 --out-path ${GLAD_DIR} c
  COMMENT "Generating the GL 4.5 core loader with glad")
add_library(tl_glad STATIC ${GLAD_DIR}/src/gl.c)
target_include_directories(tl_glad PUBLIC ${GLAD_DIR}/include)
target_compile_options(tl_glad PRIVATE -w)

tl_add_layer(tl_gpu ${CMAKE_CURRENT_SOURCE_DIR} DEPS tl_core tl_glad PkgConfig::OSMESA glfw ${CMAKE_DL_LIBS})
