file(GLOB SYNTH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(synth_test ${SYNTH_TEST_SOURCES})
target_link_libraries(synth_test PRIVATE synth viaface_test_common GTest::gtest_main)
# Tests that read ../shared/data (VIAFACE_ASSETS) carry the label `data`; keep this list in step.
set(SYNTH_DATA_TESTS "ObjIo.IctNeutral*:FaceCatalog.AutoPrefersIct*:FaceCatalog.MakeHumanIsBuilt*:FaceAssets.ImportVerifies*:BlendshapeRig.MakeHumanRecipe*:BlendshapeRig.IctRecipe*:FaceAcousticsDataTest.*")
gtest_discover_tests(synth_test TEST_FILTER "-${SYNTH_DATA_TESTS}" PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(synth_test TEST_FILTER "${SYNTH_DATA_TESTS}" PROPERTIES LABELS "data" DISCOVERY_TIMEOUT 60
                     ENVIRONMENT "VIAFACE_CACHE=${CMAKE_BINARY_DIR}/test-cache")
