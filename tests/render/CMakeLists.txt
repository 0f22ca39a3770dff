file(GLOB RENDER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(render_test ${RENDER_TEST_SOURCES})
target_link_libraries(render_test PRIVATE render viaface_test_common GTest::gtest_main)
gtest_discover_tests(render_test PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
