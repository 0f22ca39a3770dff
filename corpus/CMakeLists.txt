# corpus: recordings — marker tracks and their file formats, head motion, audio, labels, the corpus
# layout with its checks, statistics and import. Depends on base.
file(GLOB CORPUS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(corpus STATIC ${CORPUS_SOURCES})
target_include_directories(corpus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# libswresample (in PkgConfig::FFMPEG) for ResampleAudio; nlohmann_json for the manifest,
# the marker mapping and JSON labels.
target_link_libraries(corpus PUBLIC base Eigen3::Eigen
                             PRIVATE PkgConfig::SNDFILE PkgConfig::FFMPEG nlohmann_json::nlohmann_json)
