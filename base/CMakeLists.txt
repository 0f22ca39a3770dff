# base: what every library needs and none owns — errors, atomic files and folders, checksums
# (zlib's CRC-32, OpenSSL's SHA-256), whole-file reads, UTF-8, the binary container of our
# files, cached artefacts. Depends on nothing of ours.
file(GLOB BASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(base STATIC ${BASE_SOURCES})
target_include_directories(base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(base PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen
                           PRIVATE ZLIB::ZLIB OpenSSL::Crypto)
target_compile_definitions(base PRIVATE VIAFACE_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
