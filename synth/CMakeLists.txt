# synth: face model and estimator, faces (built-in, imported), the animate pipeline, and the glue
# from corpora and face motion to acoustics (face_acoustics). Links corpus, codex, render, acoustics.
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(synth STATIC ${SYNTH_SOURCES})
target_include_directories(synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(synth PUBLIC corpus codex render acoustics Eigen3::Eigen
                            PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto CURL::libcurl Threads::Threads)
# Where the project's own face data (recipes, marker placements) lives in the source tree;
# installed copies are looked up beside the binary first.
# flite: English front end and voice (Debian flite1-dev ships no CMake or pkg-config file).
find_library(FLITE_LIBRARY flite REQUIRED)
find_library(FLITE_SLT_LIBRARY flite_cmu_us_slt REQUIRED)
find_library(FLITE_USENGLISH_LIBRARY flite_usenglish REQUIRED)
find_library(FLITE_CMULEX_LIBRARY flite_cmulex REQUIRED)
target_link_libraries(synth PRIVATE ${FLITE_SLT_LIBRARY} ${FLITE_USENGLISH_LIBRARY} ${FLITE_CMULEX_LIBRARY}
                                    ${FLITE_LIBRARY} m)
# espeak-ng: the Japanese voice (from kana) with timed phonemes.
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
target_link_libraries(synth PRIVATE PkgConfig::ESPEAK_NG)
# The gestural model's target table is data (data/corpus/gesture_targets.txt) compiled in, generated
# at configure time so there is one copy; editing the file re-runs the configure step.
set(GESTURE_TARGETS_FILE ${PROJECT_SOURCE_DIR}/data/corpus/gesture_targets.txt)
file(READ ${GESTURE_TARGETS_FILE} VIAFACE_GESTURE_TARGETS_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/gesture_targets_table.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/gesture_targets_table.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GESTURE_TARGETS_FILE})
target_include_directories(synth PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(synth PRIVATE VIAFACE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
