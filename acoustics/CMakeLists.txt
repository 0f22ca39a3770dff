# acoustics: speech analysis (LPC, LSP, pitch), the linear face-to-acoustics model, speech
# synthesis from its parameters, forced alignment (PocketSphinx), the P.56 active speech level and
# noises for speech-in-noise material. Depends on corpus.
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which does not exist (the headers are
# under the multiarch folder), and CMake refuses imported targets with missing folders: keep
# only the include folders that exist.
set(POCKETSPHINX_EXISTING_INCLUDE_DIRS "")
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(IS_DIRECTORY "${dir}")
    list(APPEND POCKETSPHINX_EXISTING_INCLUDE_DIRS "${dir}")
  endif()
endforeach()
file(GLOB ACOUSTICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(acoustics STATIC ${ACOUSTICS_SOURCES})
target_include_directories(acoustics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${POCKETSPHINX_EXISTING_INCLUDE_DIRS})
target_link_directories(acoustics PRIVATE ${POCKETSPHINX_LIBRARY_DIRS})
target_link_libraries(acoustics PUBLIC corpus Eigen3::Eigen PRIVATE ${POCKETSPHINX_LIBRARIES} nlohmann_json::nlohmann_json)
