# face: the face model and its estimator (paper eqs. 1-15), the .vfm file, the built-in head,
# blendshape rigs and posture import (OBJ), the face catalog, and the third-party assets (sha256,
# zip members through zlib, downloads through libcurl). Depends on corpus and render.
file(GLOB FACE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(face STATIC ${FACE_SOURCES})
target_include_directories(face PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(face PUBLIC corpus render Eigen3::Eigen
                           PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB CURL::libcurl)
# Where the project's own face data (recipes, marker placements) lives in the source tree;
# installed copies are looked up beside the binary first.
target_compile_definitions(face PRIVATE VIAFACE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
