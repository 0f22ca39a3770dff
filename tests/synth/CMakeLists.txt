file(GLOB SYNTH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(synth_test ${SYNTH_TEST_SOURCES})
target_link_libraries(synth_test PRIVATE synth viaface_test_common GTest::gtest_main)
gtest_discover_tests(synth_test PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
