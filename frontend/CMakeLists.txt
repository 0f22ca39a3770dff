# frontend: text → timed phones — the speech types, the flite (English) and espeak-ng (Japanese)
# voices, English normalisation, Japanese kana and romaji, language detection, chunking for
# streaming, and recording-script selection. Depends on corpus only (corpus::Audio in the speech
# types; base's errors and UTF-8 through it) and on the two voices; no frontend file includes a
# codex, face, render, acoustics or synth header.
file(GLOB FRONTEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(frontend STATIC ${FRONTEND_SOURCES})
target_include_directories(frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(frontend PUBLIC corpus PRIVATE Threads::Threads)
# flite: English front end and voice (Debian flite1-dev ships no CMake or pkg-config file).
find_library(FLITE_LIBRARY flite REQUIRED)
find_library(FLITE_SLT_LIBRARY flite_cmu_us_slt REQUIRED)
find_library(FLITE_USENGLISH_LIBRARY flite_usenglish REQUIRED)
find_library(FLITE_CMULEX_LIBRARY flite_cmulex REQUIRED)
target_link_libraries(frontend PRIVATE ${FLITE_SLT_LIBRARY} ${FLITE_USENGLISH_LIBRARY} ${FLITE_CMULEX_LIBRARY}
                                       ${FLITE_LIBRARY} m)
# espeak-ng: the Japanese voice (from kana) with timed phonemes.
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
target_link_libraries(frontend PRIVATE PkgConfig::ESPEAK_NG)
