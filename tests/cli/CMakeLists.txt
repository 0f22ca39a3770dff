# End-to-end tests: run the viaface binary and check what a user gets (streams, durations, pixels).
file(GLOB CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(cli_test ${CLI_TEST_SOURCES})
target_link_libraries(cli_test PRIVATE synth viaface_test_common GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE VIAFACE_BINARY="$<TARGET_FILE:viaface>" VIAFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test viaface)
# The inputs made once per run (cli_fixture.h) and the defaults in the test cache: cli.fixtures.
viaface_discover_tests(cli_test cli cli TIMEOUT 600 WITH_FIXTURES)
