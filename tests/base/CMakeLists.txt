viaface_test_executable(base base)
viaface_discover_tests(base_test base unit)
