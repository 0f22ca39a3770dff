# End-to-end tests: run the viaface binary and check what a user gets (streams, durations, pixels).
add_executable(cli_test cli_test.cpp corpus_cli_test.cpp viapoint_cli_test.cpp codex_cli_test.cpp say_cli_test.cpp acoustics_cli_test.cpp
               animate_audio_cli_test.cpp)
target_link_libraries(cli_test PRIVATE synth viaface_test_common GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_test PRIVATE VIAFACE_BINARY="$<TARGET_FILE:viaface>")
add_dependencies(cli_test viaface)
# Every test is in exactly one of three discovered sets (set_tests_properties does not reach
# discovered tests, so each set carries its own properties):
# - data: needs ../shared/data (VIAFACE_ASSETS), label `data`;
# - slow: builds the default corpus, codex or acoustic model on a fresh cache (over 100 s under
#   load), label `cli` with a 600 s timeout: every say test (Say*) and animate --audio face;
# - the rest: label `cli`, 300 s.
set(CLI_DATA_TESTS "CliTest.TheIctFace*:ViaPointCliDataTest.*")
set(CLI_SLOW_TESTS "Say*:AnimateAudioCliTest.*")
gtest_discover_tests(cli_test TEST_FILTER "-${CLI_DATA_TESTS}:${CLI_SLOW_TESTS}" PROPERTIES LABELS "cli" TIMEOUT 300
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(cli_test TEST_FILTER "${CLI_SLOW_TESTS}" PROPERTIES LABELS "cli" TIMEOUT 600
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(cli_test TEST_FILTER "${CLI_DATA_TESTS}" PROPERTIES LABELS "data" TIMEOUT 300
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache" DISCOVERY_TIMEOUT 60)
