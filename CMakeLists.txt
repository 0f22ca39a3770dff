cmake_minimum_required(VERSION 3.25)
project(viaface VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Checks that guard invariants stay on in Release (STYLE.md: programmer errors abort).
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
add_compile_options(-Wall -Wextra)

option(VIAFACE_BUILD_TESTS "Build the test suite" ON)
option(VIAFACE_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(VIAFACE_WERROR "Treat compiler warnings as errors (.ci/run turns it on)" OFF)
if(VIAFACE_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET
  libavformat libavcodec libavutil libswscale libswresample)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(CURL REQUIRED)
find_package(ZLIB REQUIRED)
# Debian's libtinygltf-dev: the shared libtinygltf.so (its own stb_image and nlohmann-json inside).
find_package(TinyGLTF REQUIRED)

# Libraries in dependency order; each sees another only through target_link_libraries, so the
# compiler enforces the arrows (a header of a library not linked is not on the include path).
#   base      -> (nothing of ours)  errors, atomic files and folders, checksums, UTF-8, container, cache
#   corpus    -> base               recordings: marker tracks, head motion, audio, labels, formats
#   codex     -> corpus             minimum-jerk splines, via points, the codex, the .vpt bitstream
#   acoustics -> corpus             LPC/LSP, face-to-acoustics, synthesis, forced alignment
#   render    -> base               OSMesa renderer, movie muxing, stills, plots
#   face      -> corpus, render     face model and estimator, built-in head, rigs, assets
#   frontend  -> corpus             text -> timed phones: flite, espeak-ng, English, Japanese
#   synth     -> all above          the pipelines: say, animate, simulation, training
#   tools     -> synth              the viaface CLI
add_subdirectory(base)
add_subdirectory(corpus)
add_subdirectory(codex)
add_subdirectory(acoustics)
add_subdirectory(render)
add_subdirectory(face)
add_subdirectory(frontend)
add_subdirectory(synth)
add_subdirectory(tools)
add_subdirectory(web)  # the browser viewer's script (Node.js, npm): target web_viewer
if(VIAFACE_FUZZ)  # libFuzzer targets: tools/fuzz.sh configures a clang build with this on
  add_subdirectory(fuzz)
endif()

# The tests need GoogleTest (tools/test.sh installs it); ./viaface, which builds only the CLI,
# configures without it.
if(VIAFACE_BUILD_TESTS)
  find_package(GTest)
  if(GTest_FOUND)
    enable_testing()
    include(GoogleTest)
    add_subdirectory(tests)
  else()
    message(STATUS "GoogleTest not found: the tests are not configured (tools/test.sh installs it)")
  endif()
endif()
