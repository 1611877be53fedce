cmake_minimum_required(VERSION 3.25)
project(timelight VERSION 0.1.0 LANGUAGES C CXX)

# Build options. The test command builds tests; benchmarks are a separate opt-in build.
option(TL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TL_BUILD_BENCH "Build the Google Benchmark programs in bench/" OFF)
option(TL_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TL_CORE_ONLY "Build only core/ and the CPU part of solvers/, no Qt or GL (the sanitizer build)" OFF)
option(TL_BUILD_FUZZ "Build the libFuzzer programs of tests/fuzz with clang, ASan and UBSan (core and the modes' document readers only; scripts/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# -fPIC everywhere (libraries and executables alike), so one precompiled header serves all targets.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Floating point: no contraction, so a SIMD body and its scalar tail compute the same bits and
# a chunked render is bit-identical to a whole one whatever the thread count.
add_compile_options(-fPIC -Wall -Wextra -Wpedantic -Wno-missing-field-initializers -ffp-contract=off)
if(TL_SANITIZE)
  # GCC 12 reports false -Wmaybe-uninitialized in <regex> under the sanitizers.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

if(TL_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TL_BUILD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer in every library; the fuzz programs add -fsanitize=fuzzer (its main).
  # Nothing else is built: no tests, GL, Qt, vision or solvers.
  set(TL_CORE_ONLY ON CACHE BOOL "" FORCE)
  set(TL_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TimelightHelpers)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video optflow ximgproc features2d calib3d tracking)
find_package(OpenImageIO REQUIRED)
find_package(Imath REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(glm REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # light-painting lighting images (bundle v2)

# Where the installed/built program finds its shaders and resources.
set(TL_SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
set(TL_RESOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/resources)

# Layers, bottom up (DESIGN.md): core, gpu; solvers, vision, temporal; the modes; app and cli.
add_subdirectory(src/core)
if(NOT TL_CORE_ONLY)
  find_package(OpenGL REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_package(glfw3 3.3 REQUIRED)
  add_subdirectory(src/gpu)
endif()
if(NOT TL_BUILD_FUZZ)
  add_subdirectory(src/solvers)
endif()
if(NOT TL_CORE_ONLY)
  add_subdirectory(src/vision)
  add_subdirectory(src/temporal)
  add_subdirectory(src/mix)
  add_subdirectory(src/shutter)
  add_subdirectory(src/motionblur)
  add_subdirectory(src/lightpaint)
  add_subdirectory(src/retime)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets OpenGL OpenGLWidgets Svg Test)
  add_subdirectory(src/app)
  add_subdirectory(src/cli)
  include(TimelightPackage)  # install rules and `cpack -G DEB`
endif()

if(TL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(TL_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(TL_BUILD_BENCH AND NOT TL_CORE_ONLY)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
