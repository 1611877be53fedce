# The installed layout and the Debian package (docs/building.md, "The Debian package"):
#   bin/timelight                        the launcher
#   lib/timelight/libtimelight-*.so      the engine, studio and OpenImageIO modules
#   share/timelight/shaders, resources   found from the modules' own folder (core/install_layout.h)
#   share/timelight/farm                 the Slurm and shell-farm recipes (docs/farm.md)
#   share/applications, icons, mime      the desktop entry, its icon, the project MIME type
# `cmake --build build && cd build && cpack -G DEB` makes timelight_<version>_amd64.deb. Nothing
# installed names the build tree: the launcher finds the modules from its own path, the studio
# module finds the engine by RUNPATH $ORIGIN, the other modules need system libraries only.

# `install` and cpack take what was built (scripts/build.sh builds everything) instead of
# building every target, tests included, first.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

install(TARGETS timelight RUNTIME DESTINATION bin)
install(TARGETS timelight_engine timelight_studio timelight_oiio LIBRARY DESTINATION lib/timelight)
set_target_properties(timelight_studio PROPERTIES INSTALL_RPATH "$ORIGIN")
install(DIRECTORY ${TL_SHADER_DIR}/ DESTINATION share/timelight/shaders)
install(DIRECTORY ${TL_RESOURCE_DIR}/ DESTINATION share/timelight/resources)
# The farm recipes (docs/farm.md), run from there on nodes that have the package.
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/farm/slurm-render.sh ${PROJECT_SOURCE_DIR}/scripts/farm/parallel-render.sh
                 ${PROJECT_SOURCE_DIR}/scripts/farm/farm-task.sh
        DESTINATION share/timelight/farm)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/farm/farm-common.sh DESTINATION share/timelight/farm)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/timelight.desktop DESTINATION share/applications)
install(FILES ${PROJECT_SOURCE_DIR}/src/app/icons/timelight.svg DESTINATION share/icons/hicolor/scalable/apps)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/timelight-mime.xml DESTINATION share/mime/packages
        RENAME timelight.xml)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION share/doc/timelight RENAME copyright)

set(CPACK_PACKAGE_NAME timelight)
set(CPACK_PACKAGE_VENDOR "timelight")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "exposure decisions in post-production: light painting, motion blur, shutter, retime")
set(CPACK_PACKAGE_DESCRIPTION
    "timelight moves exposure decisions out of the camera and into post-production: a Qt desktop \
studio with four modes (light painting, motion blur, shutter, retime) and a batch command line \
that renders the same project files headless.")
set(CPACK_PACKAGE_INSTALL_DIRECTORY timelight)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "timelight maintainers")
# Debian's libraries are declared, never bundled: dpkg-shlibdeps reads every ELF file of the
# package and names the package of each library it links (Qt, OpenCV, FFmpeg, OpenImageIO, OSMesa,
# ...). Qt loads its platform plugin and its SVG icon engine, and libglvnd Mesa's drivers, by name
# at run time, where dpkg-shlibdeps cannot see them: they are listed by hand.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins, libqt6svg6, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "slurm-client, parallel")
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_GENERATOR DEB)
include(CPack)
