file(GLOB CORPUS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(corpus_test ${CORPUS_TEST_SOURCES})
target_link_libraries(corpus_test PRIVATE corpus viaface_test_common GTest::gtest_main)
# TEST_PREFIX so that `ctest -R corpus` selects this library's tests.
gtest_discover_tests(corpus_test TEST_PREFIX "corpus." TEST_FILTER "-AudioDataTest.*" PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
# Tests that read ../shared/data (VIAFACE_ASSETS) carry the label `data`.
gtest_discover_tests(corpus_test TEST_PREFIX "corpus." TEST_FILTER "AudioDataTest.*" PROPERTIES LABELS "data" DISCOVERY_TIMEOUT 60)
