# End-to-end tests: run the viaface binary and check what a user gets (streams, durations, pixels).
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE synth viaface_test_common GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE VIAFACE_BINARY="$<TARGET_FILE:viaface>")
add_dependencies(cli_test viaface)
gtest_discover_tests(cli_test PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache" DISCOVERY_TIMEOUT 60)
