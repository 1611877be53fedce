# Fuzz targets (docs/building.md, "Fuzzing"). Each NAME.cpp holds one function, fuzzOne, built
#  - by the fuzz build (TL_BUILD_FUZZ: clang, libFuzzer, ASan, UBSan; scripts/fuzz.sh) into
#    fuzz_NAME, a libFuzzer program;
#  - by every other build into fuzz_replay_NAME, which ctest runs (Fuzz.Replay.NAME, label fuzz)
#    on every file of seeds/NAME and of tests/corpus/NAME, the inputs that once failed.
# A project target needs its mode's library; a build without it (TL_CORE_ONLY) leaves it out.
set(fuzz_media sequence_pattern image_reader video_reader)
set(fuzz_modes mix shutter motionblur lightpaint retime)

add_library(tl_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(tl_fuzz_support PUBLIC tl_core)
target_include_directories(tl_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_precompile_headers(tl_fuzz_support REUSE_FROM tl_core)

if(TL_BUILD_FUZZ)
  # The modes' document readers alone (and the little they call), not the modes' libraries:
  # the fuzz build has no GL, vision or solvers.
  set(doc_sources_mix mix/document.cpp)
  set(doc_sources_shutter shutter/document.cpp shutter/presets.cpp temporal/shutter_function.cpp
                          temporal/interpolation.cpp)
  set(doc_sources_motionblur motionblur/document.cpp)
  set(doc_sources_lightpaint lightpaint/document.cpp)
  set(doc_sources_retime retime/document.cpp)
  foreach(mode ${fuzz_modes})
    list(TRANSFORM doc_sources_${mode} PREPEND ${PROJECT_SOURCE_DIR}/src/)
    add_library(tl_fuzz_${mode}_document STATIC ${doc_sources_${mode}})
    target_link_libraries(tl_fuzz_${mode}_document PUBLIC tl_core)
    target_precompile_headers(tl_fuzz_${mode}_document REUSE_FROM tl_core)
  endforeach()
endif()

function(tl_add_fuzz_target name lib)
  if(TL_BUILD_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${name}.cpp libfuzzer_entry.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} ${name}.cpp replay_main.cpp)
    add_test(NAME Fuzz.Replay.${name}
             COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name} ${PROJECT_SOURCE_DIR}/tests/corpus/${name})
    set_tests_properties(Fuzz.Replay.${name} PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
  target_link_libraries(${exe} PRIVATE tl_fuzz_support ${lib})
  target_precompile_headers(${exe} REUSE_FROM tl_core)
endfunction()

foreach(name ${fuzz_media})
  tl_add_fuzz_target(${name} tl_core)
endforeach()
foreach(mode ${fuzz_modes})
  if(TL_BUILD_FUZZ)
    tl_add_fuzz_target(${mode}_project tl_fuzz_${mode}_document)
  elseif(TARGET tl_${mode})
    tl_add_fuzz_target(${mode}_project tl_${mode})
  endif()
endforeach()
