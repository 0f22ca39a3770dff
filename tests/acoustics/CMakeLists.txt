file(GLOB ACOUSTICS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(acoustics_test ${ACOUSTICS_TEST_SOURCES})
# synth only for flite speech, whose phone times are the known answer of the accuracy test.
target_link_libraries(acoustics_test PRIVATE acoustics synth viaface_test_common GTest::gtest_main)
# TEST_PREFIX so that `ctest -R acoustics` selects this library's tests. The PocketSphinx model and
# the LibriVox utterances are Debian packages (pocketsphinx-en-us, pocketsphinx-testdata); suites
# named *DataTest read ../shared/data (VIAFACE_ASSETS: the MOCHA-TIMIT sample) and carry `data`.
gtest_discover_tests(acoustics_test TEST_PREFIX "acoustics." TEST_FILTER "-*DataTest.*" PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(acoustics_test TEST_PREFIX "acoustics." TEST_FILTER "*DataTest.*" PROPERTIES LABELS "data" DISCOVERY_TIMEOUT 60)
