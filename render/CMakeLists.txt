# render: OSMesa offscreen renderer, PNG stills, FFmpeg movie muxing, SVG plots, glTF files.
# Depends on base.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(render STATIC ${RENDER_SOURCES})
target_include_directories(render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OSMesa alone, never libGL beside it (GL calls would then silently go to the wrong library).
target_link_libraries(render PUBLIC base Eigen3::Eigen
                             PRIVATE PkgConfig::OSMESA PkgConfig::FFMPEG TinyGLTF::TinyGLTF Threads::Threads)
# The web viewer's bundle as the build tree makes it (web/CMakeLists.txt): where WebViewerBundle()
# looks last, e.g. for a test binary that is not beside build/web/.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/src/web_viewer.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             VIAFACE_WEB_BUNDLE_BUILT="${CMAKE_BINARY_DIR}/web/viewer.bundle.js")
