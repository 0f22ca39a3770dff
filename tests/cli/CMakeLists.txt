# End-to-end tests: run the viaface binary and check what a user gets (streams, durations, pixels).
add_executable(cli_test cli_test.cpp corpus_cli_test.cpp viapoint_cli_test.cpp codex_cli_test.cpp say_cli_test.cpp acoustics_cli_test.cpp)
target_link_libraries(cli_test PRIVATE synth viaface_test_common GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE VIAFACE_BINARY="$<TARGET_FILE:viaface>")
add_dependencies(cli_test viaface)
# Tests that need ../shared/data (VIAFACE_ASSETS) carry the label `data` instead of `cli`.
set(CLI_DATA_TESTS "CliTest.TheIctFace*:ViaPointCliDataTest.*")
gtest_discover_tests(cli_test TEST_FILTER "-${CLI_DATA_TESTS}" PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(cli_test TEST_FILTER "${CLI_DATA_TESTS}" PROPERTIES LABELS "data" TIMEOUT 300
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache" DISCOVERY_TIMEOUT 60)
