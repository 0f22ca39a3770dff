# synth: the pipelines — say, animate, corpus simulation (with its gestural model), codex
# training, face acoustics, via-point coding, and the phone mapping from a front end onto a codex.
# Links every library below it.
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(synth STATIC ${SYNTH_SOURCES})
target_include_directories(synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(synth PUBLIC face frontend codex acoustics render corpus base Eigen3::Eigen
                            PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
# The gestural model's target table is data (data/corpus/gesture_targets.txt) compiled in, generated
# at configure time so there is one copy; editing the file re-runs the configure step.
set(GESTURE_TARGETS_FILE ${PROJECT_SOURCE_DIR}/data/corpus/gesture_targets.txt)
file(READ ${GESTURE_TARGETS_FILE} VIAFACE_GESTURE_TARGETS_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/gesture_targets_table.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/gesture_targets_table.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GESTURE_TARGETS_FILE})
target_include_directories(synth PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
