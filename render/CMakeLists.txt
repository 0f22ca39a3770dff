# render: OSMesa offscreen renderer, PNG stills, FFmpeg movie muxing, SVG plots, glTF files.
# Depends on base.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(render STATIC ${RENDER_SOURCES})
target_include_directories(render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OSMesa alone, never libGL beside it (GL calls would then silently go to the wrong library).
target_link_libraries(render PUBLIC base Eigen3::Eigen
                             PRIVATE PkgConfig::OSMESA PkgConfig::FFMPEG TinyGLTF::TinyGLTF Threads::Threads)
