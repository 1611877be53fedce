# core/: images, colour, media I/O, caches, geometry, keyframes, documents, errors, progress.
# No Qt and no GL here.
tl_add_layer(tl_core ${CMAKE_CURRENT_SOURCE_DIR}
  DEPS ${OpenCV_LIBS} OpenImageIO::OpenImageIO Imath::Imath nlohmann_json::nlohmann_json
       PkgConfig::FFMPEG PkgConfig::RSVG Threads::Threads glm::glm)
target_include_directories(tl_core PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(tl_core PUBLIC TL_VERSION="${PROJECT_VERSION}"
  TL_SHADER_DIR="${TL_SHADER_DIR}" TL_RESOURCE_DIR="${TL_RESOURCE_DIR}")
# One precompiled header for the heavy third-party headers, reused by every other target.
target_precompile_headers(tl_core PRIVATE
  <vector> <string> <memory> <span> <optional> <variant> <functional>
  <nlohmann/json.hpp> <opencv2/core.hpp> <OpenImageIO/imageio.h>)
