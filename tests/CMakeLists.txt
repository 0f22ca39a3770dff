# One test executable per library, plus end-to-end CLI tests (cli_test).
# Labels, by a naming rule rather than a hand-kept list:
#   data      a suite named *DataTest reads the third-party data (VIAFACE_ASSETS = ../shared/data;
#             VIAFACE_REQUIRE_ASSETS=1 turns its skip, when the data is absent, into a failure);
#   cli       a test of cli_test (it runs the viaface binary);
#   fixtures  the steps that make the heavy fixtures (below);
#   unit      everything else.
# Heavy fixtures (simulated corpora, codexes, models) are made once per ctest run, not once per
# test: `fixtures.clear` empties ${VIAFACE_TEST_FIXTURES}, then `PREFIX.fixtures` (the
# MakeFixtures.* tests of an executable, FIXTURES_SETUP) writes them there, and the suites named
# in FIXTURE_SUITES (FIXTURES_REQUIRED) start after it. tests/common/test_fixture.h.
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

# viaface_discover_tests(TARGET PREFIX LABEL [TIMEOUT s] [FIXTURE_SUITES suite...]): the tests of
# TARGET, those of *DataTest suites labelled `data`, the others LABEL. With FIXTURE_SUITES, the
# test PREFIX.fixtures runs TARGET's MakeFixtures.* tests once, and those suites wait for it.
function(viaface_discover_tests target prefix label)
  cmake_parse_arguments(ARG "" "TIMEOUT" "FIXTURE_SUITES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # ENVIRONMENT last and with one value (see above); TIMEOUT before it.
  set(common TIMEOUT ${ARG_TIMEOUT} ENVIRONMENT "VIAFACE_CACHE=${VIAFACE_TEST_CACHE}")
  set(apart "MakeFixtures.*")  # the tests discovered on their own below
  set(readers_unit "")
  set(readers_data "")
  foreach(suite IN LISTS ARG_FIXTURE_SUITES)
    string(APPEND apart ":${suite}.*")
    if(suite MATCHES "DataTest$")
      list(APPEND readers_data "${suite}.*")
    else()
      list(APPEND readers_unit "${suite}.*")
    endif()
  endforeach()
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}." TEST_FILTER "-*DataTest.*:${apart}"
                       PROPERTIES LABELS "${label}" ${common} DISCOVERY_TIMEOUT 60)
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}." TEST_FILTER "*DataTest.*-${apart}"
                       PROPERTIES LABELS "data" ${common} DISCOVERY_TIMEOUT 60)
  if(NOT ARG_FIXTURE_SUITES)
    return()
  endif()
  add_test(NAME ${prefix}.fixtures COMMAND ${target} --gtest_filter=MakeFixtures.*)
  set_tests_properties(${prefix}.fixtures PROPERTIES LABELS fixtures FIXTURES_REQUIRED fixtures_cleared
                       FIXTURES_SETUP ${prefix}_fixtures ${common})
  foreach(kind unit data)
    if(readers_${kind})
      list(JOIN readers_${kind} ":" filter)
      set(kind_label "${label}")
      if(kind STREQUAL "data")
        set(kind_label "data")
      endif()
      gtest_discover_tests(${target} TEST_PREFIX "${prefix}." TEST_FILTER "${filter}"
                           PROPERTIES LABELS "${kind_label}" FIXTURES_REQUIRED ${prefix}_fixtures ${common}
                           DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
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
