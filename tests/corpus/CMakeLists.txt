file(GLOB CORPUS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(corpus_test ${CORPUS_TEST_SOURCES})
target_link_libraries(corpus_test PRIVATE corpus viaface_test_common GTest::gtest_main)
# TEST_PREFIX so that `ctest -R corpus` selects this library's tests.
# Convention: a test suite that reads ../shared/data (VIAFACE_ASSETS) is named *DataTest and
# carries the label `data`; every other suite is `unit`.
gtest_discover_tests(corpus_test TEST_PREFIX "corpus." TEST_FILTER "-*DataTest.*" PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(corpus_test TEST_PREFIX "corpus." TEST_FILTER "*DataTest.*" PROPERTIES LABELS "data" DISCOVERY_TIMEOUT 60)
