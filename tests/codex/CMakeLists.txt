viaface_test_executable(codex codex)
viaface_discover_tests(codex_test codex unit)
