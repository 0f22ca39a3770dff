viaface_test_executable(render render)
viaface_discover_tests(render_test render unit)
