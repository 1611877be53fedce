# core/: images, colour, media I/O, caches, geometry, keyframes, documents, errors, progress.
# No Qt and no GL here.
# OpenImageIO is not linked: it is loaded, for the formats that need it, from its own module
# (core/io/oiio_api.h); PNG and EXR go through libpng and OpenEXR.
find_package(PNG REQUIRED)
find_package(OpenEXR REQUIRED)
tl_add_layer(tl_core ${CMAKE_CURRENT_SOURCE_DIR}
  DEPS ${OpenCV_LIBS} Imath::Imath OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json
       PkgConfig::FFMPEG PkgConfig::RSVG Threads::Threads glm::glm ${CMAKE_DL_LIBS}
  EXCLUDE io/oiio)
target_include_directories(tl_core PUBLIC ${OpenCV_INCLUDE_DIRS})
# OpenEXR's core (C) library checks a file's header before the C++ library reads it (exr_io.cpp).
target_link_libraries(tl_core PRIVATE OpenEXR::OpenEXRCore)
target_compile_definitions(tl_core PUBLIC TL_VERSION="${PROJECT_VERSION}"
  TL_SHADER_DIR="${TL_SHADER_DIR}" TL_RESOURCE_DIR="${TL_RESOURCE_DIR}")
# Where a program of the build tree (a test) finds the OpenImageIO module.
set_source_files_properties(io/oiio_loader.cpp PROPERTIES COMPILE_DEFINITIONS TL_MODULE_DIR="${PROJECT_BINARY_DIR}/lib")
# One precompiled header for the heavy third-party headers, reused by every other target.
target_precompile_headers(tl_core PRIVATE
  <vector> <string> <memory> <span> <optional> <variant> <functional>
  <nlohmann/json.hpp> <opencv2/core.hpp>)

# libtimelight-oiio.so: OpenImageIO behind a C interface, needing nothing of tl_core. Whatever
# links tl_core can load it, so it is built with it.
add_library(timelight_oiio MODULE io/oiio/oiio_module.cpp)
target_include_directories(timelight_oiio PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(timelight_oiio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(timelight_oiio PROPERTIES OUTPUT_NAME timelight-oiio PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
add_dependencies(tl_core timelight_oiio)
