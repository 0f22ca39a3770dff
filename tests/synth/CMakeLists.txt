viaface_test_executable(synth synth)
viaface_discover_tests(synth_test synth unit WITH_FIXTURES)
