# tl_add_layer(NAME DIR [DEPS ...] [EXCLUDE subdir ...]): a static library made of every .cpp
# under DIR (but the EXCLUDEd subfolders), so adding a source file needs no edit here. Headers
# are included as "core/image/image.h" from src/.
function(tl_add_layer name dir)
  cmake_parse_arguments(ARG "" "" "DEPS;EXCLUDE" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cpp ${dir}/*.c)
  foreach(ex ${ARG_EXCLUDE})
    list(FILTER srcs EXCLUDE REGEX "^${dir}/${ex}/")
  endforeach()
  if(NOT srcs)  # a layer with headers only, so far
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  if(NOT name STREQUAL "tl_core")
    target_precompile_headers(${name} REUSE_FROM tl_core)
  endif()
endfunction()

# tl_add_test_folder(DIR LABEL DEPS...): one GoogleTest executable per test folder (tests/core/io,
# tests/gpu, ...), its tests registered with ctest under LABEL.
function(tl_add_test_folder dir label)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/tests ${dir})
  string(REPLACE "/" "_" exe "tl_${rel}_tests")
  add_executable(${exe} ${srcs})
  target_link_libraries(${exe} PRIVATE tl_testsupport ${ARG_DEPS} GTest::gtest_main GTest::gmock)
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_precompile_headers(${exe} REUSE_FROM tl_core)
  gtest_discover_tests(${exe} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endfunction()
