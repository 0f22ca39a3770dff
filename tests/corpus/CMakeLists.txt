viaface_test_executable(corpus corpus)
viaface_discover_tests(corpus_test corpus unit)
