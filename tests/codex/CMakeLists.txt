file(GLOB CODEX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(codex_test ${CODEX_TEST_SOURCES})
target_link_libraries(codex_test PRIVATE codex viaface_test_common GTest::gtest_main)
# TEST_PREFIX so that `ctest -R codex` selects this library's tests.
# Convention: a test suite that reads ../shared/data (VIAFACE_ASSETS) is named *DataTest and
# carries the label `data`; every other suite is `unit`.
gtest_discover_tests(codex_test TEST_PREFIX "codex." TEST_FILTER "-*DataTest.*" PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(codex_test TEST_PREFIX "codex." TEST_FILTER "*DataTest.*" PROPERTIES LABELS "data" DISCOVERY_TIMEOUT 60)
