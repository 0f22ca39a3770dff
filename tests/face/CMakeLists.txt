viaface_test_executable(face face)
viaface_discover_tests(face_test face unit)
