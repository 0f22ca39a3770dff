file(GLOB ACOUSTICS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(acoustics_test ${ACOUSTICS_TEST_SOURCES})
# synth only for flite speech, whose phone times are the known answer of the accuracy test.
target_link_libraries(acoustics_test PRIVATE acoustics synth viaface_test_common GTest::gtest_main)
# TEST_PREFIX so that `ctest -R acoustics` selects this library's tests. No test reads
# VIAFACE_ASSETS: the model and the LibriVox utterances are Debian packages (pocketsphinx-en-us,
# pocketsphinx-testdata), and tests skip with a message when they are absent.
gtest_discover_tests(acoustics_test TEST_PREFIX "acoustics." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
