# One test executable per library, plus end-to-end CLI tests.
# Labels: unit (no external data), data (needs VIAFACE_ASSETS = ../shared/data), cli (runs the viaface binary).
add_library(viaface_test_common INTERFACE)
target_include_directories(viaface_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

add_subdirectory(corpus)
add_subdirectory(codex)
add_subdirectory(acoustics)
add_subdirectory(render)
add_subdirectory(synth)
add_subdirectory(cli)
