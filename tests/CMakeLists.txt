# One test executable per library, plus end-to-end CLI tests (cli_test).
# Labels, by a naming rule rather than a hand-kept list:
#   data  a suite named *DataTest reads the third-party data (VIAFACE_ASSETS = ../shared/data);
#   cli   a test of cli_test (it runs the viaface binary);
#   unit  everything else.
# Heavy fixtures are made once per ctest run by FIXTURES_SETUP tests (fixtures/CMakeLists.txt).
add_library(viaface_test_common INTERFACE)
target_include_directories(viaface_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

set(VIAFACE_TEST_CACHE ${CMAKE_BINARY_DIR}/test-cache)
set(VIAFACE_TEST_FIXTURES ${CMAKE_BINARY_DIR}/test-fixtures)

# viaface_test_executable(NAME LIBRARY [EXTRA_LIBS...]): NAME_test from NAME/*_test.cpp, linking
# LIBRARY; its tests are prefixed "NAME." so that `ctest -R NAME` selects them.
function(viaface_test_executable name library)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  add_executable(${name}_test ${sources})
  target_link_libraries(${name}_test PRIVATE ${library} ${ARGN} viaface_test_common GTest::gtest_main)
endfunction()

# viaface_discover_tests(TARGET PREFIX LABEL [TIMEOUT s] [FIXTURES f...]): the tests of TARGET,
# those of *DataTest suites labelled `data`, the others LABEL.
function(viaface_discover_tests target prefix label)
  cmake_parse_arguments(ARG "" "TIMEOUT" "FIXTURES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(common ENVIRONMENT "VIAFACE_CACHE=${VIAFACE_TEST_CACHE};VIAFACE_TEST_FIXTURES=${VIAFACE_TEST_FIXTURES}"
             TIMEOUT ${ARG_TIMEOUT})
  if(ARG_FIXTURES)
    list(APPEND common FIXTURES_REQUIRED "${ARG_FIXTURES}")
  endif()
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}." TEST_FILTER "-*DataTest.*"
                       PROPERTIES LABELS "${label}" ${common} DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}." TEST_FILTER "*DataTest.*"
                       PROPERTIES LABELS "data" ${common} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(base)
add_subdirectory(corpus)
add_subdirectory(codex)
add_subdirectory(acoustics)
add_subdirectory(render)
add_subdirectory(face)
add_subdirectory(frontend)
add_subdirectory(synth)
add_subdirectory(cli)
