# cli/: the batch command line, one file per command; main.cpp dispatches.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER cli_srcs EXCLUDE REGEX ".*/main\\.cpp$")
add_library(tl_cli_lib STATIC ${cli_srcs})
target_include_directories(tl_cli_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
# Modes register themselves through static objects: link their libraries whole.
target_link_libraries(tl_cli_lib PUBLIC tl_core tl_gpu)
foreach(mode tl_mix tl_shutter tl_motionblur tl_lightpaint tl_retime)
  get_target_property(type ${mode} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    target_link_libraries(tl_cli_lib PUBLIC "$<LINK_LIBRARY:WHOLE_ARCHIVE,${mode}>")
  endif()
endforeach()
add_executable(timelight main.cpp)
# The executable is both the batch command line and the studio (app/), which it opens when
# given no command or a file.
target_link_libraries(timelight PRIVATE tl_cli_lib tl_app)
set_target_properties(timelight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
