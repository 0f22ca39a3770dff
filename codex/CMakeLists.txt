# codex: face motion as via points — minimum-jerk splines, via-point extraction, the .vpt
# bitstream and its entropy coder, rate-distortion baselines (later: the triphone codex).
# Depends on corpus (errors, marker tracks) and Ceres (via-point time refinement).
find_package(Ceres REQUIRED)
file(GLOB CODEX_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(codex STATIC ${CODEX_SOURCES})
target_include_directories(codex PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(codex PUBLIC corpus Eigen3::Eigen PRIVATE Ceres::ceres)
