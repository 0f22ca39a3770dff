# One test executable per library, plus end-to-end CLI tests (cli_test).
# Labels, by a naming rule rather than a hand-kept list:
#   data      a suite named *DataTest reads the third-party data (VIAFACE_ASSETS = ../shared/data;
#             VIAFACE_REQUIRE_ASSETS=1 turns its skip, when the data is absent, into a failure);
#   cli       a test of cli_test (it runs the viaface binary);
#   web       the browser viewer's node tests (tests/web/);
#   fixtures  the steps that make the heavy fixtures (below);
#   unit      everything else.
# Heavy fixtures (simulated corpora, codexes, models) are made once per ctest run, not once per
# test: `fixtures.clear` empties ${VIAFACE_TEST_FIXTURES}, then `PREFIX.fixtures` (the
# MakeFixtures.* tests of an executable, FIXTURES_SETUP) writes them there, and the executable's
# other tests (FIXTURES_REQUIRED) start after it. tests/common/test_fixture.h.
add_library(viaface_test_common INTERFACE)
target_include_directories(viaface_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

set(VIAFACE_TEST_CACHE ${CMAKE_BINARY_DIR}/test-cache)
set(VIAFACE_TEST_FIXTURES ${CMAKE_BINARY_DIR}/test-fixtures)
# The fixture folder is compiled in (a test binary run by hand uses the same one; the environment
# variable VIAFACE_TEST_FIXTURES overrides it): a test's ENVIRONMENT property can carry only one
# variable through gtest_discover_tests, whose PROPERTIES split "A=1;B=2" into two arguments.
target_compile_definitions(viaface_test_common INTERFACE VIAFACE_TEST_FIXTURES_DIR="${VIAFACE_TEST_FIXTURES}")

add_test(NAME fixtures.clear COMMAND ${CMAKE_COMMAND} -E rm -rf ${VIAFACE_TEST_FIXTURES})
set_tests_properties(fixtures.clear PROPERTIES FIXTURES_SETUP fixtures_cleared LABELS fixtures)

# viaface_test_executable(NAME LIBRARY [EXTRA_LIBS...]): NAME_test from NAME/*_test.cpp, linking
# LIBRARY; its tests are prefixed "NAME." so that `ctest -R NAME` selects them.
function(viaface_test_executable name library)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  add_executable(${name}_test ${sources})
  target_link_libraries(${name}_test PRIVATE ${library} ${ARGN} viaface_test_common GTest::gtest_main)
endfunction()

# viaface_discover_tests(TARGET PREFIX LABEL [TIMEOUT s] [WITH_FIXTURES]): the tests of TARGET,
# those of *DataTest suites labelled `data`, the others LABEL. WITH_FIXTURES: the test
# PREFIX.fixtures runs TARGET's MakeFixtures.* tests once per ctest run (after fixtures.clear),
# and every other test of TARGET starts after it — a rule, so no list of suites to keep in step.
function(viaface_discover_tests target prefix label)
  cmake_parse_arguments(ARG "WITH_FIXTURES" "TIMEOUT" "" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(common TIMEOUT ${ARG_TIMEOUT})
  set(not_fixtures "")
  if(ARG_WITH_FIXTURES)
    add_test(NAME ${prefix}.fixtures COMMAND ${target} --gtest_filter=MakeFixtures.*)
    set_tests_properties(${prefix}.fixtures PROPERTIES LABELS fixtures FIXTURES_REQUIRED fixtures_cleared
                         FIXTURES_SETUP ${prefix}_fixtures TIMEOUT ${ARG_TIMEOUT}
                         ENVIRONMENT "VIAFACE_CACHE=${VIAFACE_TEST_CACHE}")
    list(APPEND common FIXTURES_REQUIRED ${prefix}_fixtures)
    set(not_fixtures ":MakeFixtures.*")
  endif()
  # ENVIRONMENT last and with one value (see above).
  list(APPEND common ENVIRONMENT "VIAFACE_CACHE=${VIAFACE_TEST_CACHE}")
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}." TEST_FILTER "-*DataTest.*${not_fixtures}"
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
add_subdirectory(web)
