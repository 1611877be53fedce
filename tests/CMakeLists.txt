# tests/ mirrors src/: one GoogleTest executable per folder, labelled by layer for `ctest -L`.
add_library(tl_testsupport STATIC support/test_support.cpp)
target_link_libraries(tl_testsupport PUBLIC tl_core GTest::gtest)
target_include_directories(tl_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_precompile_headers(tl_testsupport REUSE_FROM tl_core)
target_compile_definitions(tl_testsupport PUBLIC
  TL_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  TL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  TL_BINARY_DIR="${PROJECT_BINARY_DIR}")

file(GLOB core_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/core/*)
foreach(d ${core_dirs})
  if(IS_DIRECTORY ${d})
    tl_add_test_folder(${d} core DEPS tl_core)
  endif()
endforeach()
tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/solvers solvers DEPS tl_solvers)
add_subdirectory(fuzz)  # the fuzz targets' replay of their seeds and failed inputs

if(NOT TL_CORE_ONLY)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/solvers/gpu gpu DEPS tl_solvers_gpu)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/vision vision DEPS tl_vision)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/gpu gpu DEPS tl_gpu)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/mix mix DEPS tl_mix)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/temporal temporal DEPS tl_temporal)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/shutter shutter DEPS tl_shutter)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/motionblur motionblur DEPS tl_motionblur)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/lightpaint lightpaint DEPS tl_lightpaint)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/retime retime DEPS tl_retime)
  tl_add_test_folder(${CMAKE_CURRENT_SOURCE_DIR}/cli cli DEPS tl_cli_lib)
  add_subdirectory(app)
  if(TARGET tl_cli_tests)
    add_dependencies(tl_cli_tests timelight)
    target_compile_definitions(tl_cli_tests PRIVATE TL_EXE="$<TARGET_FILE:timelight>")
    # A full disk on demand (LD_PRELOAD) for the tests of failed writes.
    add_library(tl_enospc_shim SHARED cli/shim/enospc_shim.c)
    target_link_libraries(tl_enospc_shim PRIVATE ${CMAKE_DL_LIBS})
    add_dependencies(tl_cli_tests tl_enospc_shim)
    target_compile_definitions(tl_cli_tests PRIVATE TL_ENOSPC_SHIM="$<TARGET_FILE:tl_enospc_shim>")
  endif()
  # The Debian package, unpacked into a fresh root and run from there (tests/package/deb_test.sh).
  add_test(NAME Package.DebInstallsAndRendersLikeTheBuildTree
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(Package.DebInstallsAndRendersLikeTheBuildTree PROPERTIES LABELS package TIMEOUT 300)
  # The farm recipes (scripts/farm/): a one-node Slurm cluster started by the test, and GNU parallel.
  add_test(NAME Farm.SlurmArrayMatchesOneProcess
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_test.sh $<TARGET_FILE:timelight> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Farm.SlurmArrayMatchesOneProcess PROPERTIES LABELS farm TIMEOUT 300 SKIP_RETURN_CODE 77)
  add_test(NAME Farm.ParallelChunksMatchOneProcess
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/parallel_test.sh $<TARGET_FILE:timelight> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Farm.ParallelChunksMatchOneProcess PROPERTIES LABELS farm TIMEOUT 300)
endif()
