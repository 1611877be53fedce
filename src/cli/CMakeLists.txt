# cli/: the batch command line, one file per command; run.cpp dispatches.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tl_cli_lib STATIC ${cli_srcs})
target_include_directories(tl_cli_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
# Modes register themselves through static objects: link their libraries whole.
target_link_libraries(tl_cli_lib PUBLIC tl_core tl_gpu ${CMAKE_DL_LIBS})
set(tl_modes tl_mix tl_shutter tl_motionblur tl_lightpaint tl_retime)
foreach(mode ${tl_modes})
  get_target_property(type ${mode} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    target_link_libraries(tl_cli_lib PUBLIC "$<LINK_LIBRARY:WHOLE_ARCHIVE,${mode}>")
  endif()
endforeach()

# The program is three pieces, so that a command loads only what it uses (docs/architecture.md,
# "Start-up"):
#   timelight                  the launcher (C, libc only): --help and --version, else loads
#   lib/libtimelight-engine.so every layer below app/ and the command line, linked whole; it
#                              loads, when a command opens a window,
#   lib/libtimelight-studio.so app/ (Qt), linked against the engine module.
set(tl_engine_archives tl_cli_lib tl_core tl_glad tl_gpu tl_solvers tl_solvers_gpu tl_vision tl_temporal ${tl_modes})
add_library(timelight_engine SHARED launcher/engine_module.cpp)
set(whole "")
foreach(lib ${tl_engine_archives})
  list(APPEND whole "$<TARGET_FILE:${lib}>")
endforeach()
# The archives whole (every registrar, every symbol the studio module needs), then their own
# dependencies through the mode targets (the archives again, which then add nothing).
target_link_libraries(timelight_engine PRIVATE -Wl,--whole-archive ${whole} -Wl,--no-whole-archive ${tl_modes} tl_core tl_gpu ${CMAKE_DL_LIBS})
add_dependencies(timelight_engine ${tl_engine_archives})
set_target_properties(timelight_engine PROPERTIES OUTPUT_NAME timelight-engine
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

add_library(timelight_studio SHARED $<TARGET_OBJECTS:tl_app>)
target_link_libraries(timelight_studio PRIVATE timelight_engine Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Svg)
set_target_properties(timelight_studio PROPERTIES OUTPUT_NAME timelight-studio
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

# --help is cli::helpText() as the engine prints it, made into a C string at build time.
add_executable(tl_help_text launcher/help_text_main.cpp)
target_link_libraries(tl_help_text PRIVATE timelight_engine)
target_include_directories(tl_help_text PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(tl_help_text PRIVATE TL_VERSION="${PROJECT_VERSION}")
set(help_h ${CMAKE_CURRENT_BINARY_DIR}/generated/help_text.h)
add_custom_command(OUTPUT ${help_h}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND tl_help_text ${help_h}
  DEPENDS tl_help_text
  COMMENT "Writing timelight --help from the engine's help")

add_executable(timelight launcher/main.c ${help_h})
target_include_directories(timelight PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(timelight PRIVATE TL_VERSION="${PROJECT_VERSION}")
target_link_libraries(timelight PRIVATE ${CMAKE_DL_LIBS})
# Building the program builds its modules.
add_dependencies(timelight timelight_engine timelight_studio)
set_target_properties(timelight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
