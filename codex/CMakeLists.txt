# codex: face motion as via points — minimum-jerk splines, via-point extraction, the .vpt
# bitstream and its entropy coder, rate-distortion baselines — and the triphone codex built from
# them (phone classes, the .codex file, building, unit selection, coarticulation baselines).
# Depends on corpus (marker tracks; base: errors, CRC-32), Ceres (via-point time refinement), nlohmann_json
# (the codex JSON dump) and threads (codex building extracts utterances in parallel).
find_package(Ceres REQUIRED)
file(GLOB CODEX_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(codex STATIC ${CODEX_SOURCES})
target_include_directories(codex PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(codex PUBLIC corpus base Eigen3::Eigen
                            PRIVATE Ceres::ceres nlohmann_json::nlohmann_json Threads::Threads)
