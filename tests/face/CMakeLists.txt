# zlib: the zip tests deflate the members of their hand-built archives.
viaface_test_executable(face face ZLIB::ZLIB)
viaface_discover_tests(face_test face unit)
