# app/: the studio (Qt Widgets + OpenGL). Qt code only, no algorithm: it calls the modes through
# the mode registry and draws through the gpu/ interface, whose Qt provider lives here.
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)
file(GLOB_RECURSE app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
# app/editors/<mode>/ call their mode's public API (a preset library, say); the program and the
# studio's tests link every mode whole, which resolves those symbols.
add_library(tl_app STATIC ${app_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/resources.qrc)
target_include_directories(tl_app PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tl_app PUBLIC tl_core tl_gpu Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Svg)
# Qt's headers dominate the build: one precompiled header of them (and json) for the folder.
target_precompile_headers(tl_app PRIVATE
  <vector> <string> <memory> <functional> <nlohmann/json.hpp>
  <QtCore/QtCore> <QtGui/QtGui> <QtWidgets/QtWidgets> <QtOpenGL/QtOpenGL> <QtOpenGLWidgets/QOpenGLWidget>)
