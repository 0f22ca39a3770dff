# One test executable per library, plus end-to-end CLI tests.
# Labels: unit (no external data), data (needs VIAFACE_ASSETS = ../shared/data), cli (runs the viaface binary).
add_library(viaface_test_common INTERFACE)
target_include_directories(viaface_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

foreach(dir corpus render synth cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)  # DEV-GUARD
    add_subdirectory(${dir})
  endif()
endforeach()
