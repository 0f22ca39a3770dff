# The browser viewer's tests, node scripts run by ctest (label `web`):
#   web.fixture_glb    make_test_glb.mjs: a small talking head (glb) and its WAV
#   web.fixture_page   web_viewer_page: the viewer page for them (render::FormatViewerHtml)
#   web.validate_glb   validate_glb.mjs: the Khronos glTF validator reports 0 errors
#   web.viewer         viewer_test.mjs: the page in headless Chromium (screenshots in
#                      build/test-output/web/)
# and the same on real exports (say_export.sh: `viaface say … --also glb,web,textgrid` with the
# built-in face and with the textured person face): web.fixture_say_FACE, web.validate_say_FACE,
# web.viewer_say_FACE (rest and open-vowel times from say's own TextGrid).
# A missing prerequisite (Node.js, the npm packages, Chromium) skips them, or fails them when
# VIAFACE_REQUIRE_ASSETS=1 (CI). When the exporter lands, the fixture steps become `viaface`
# runs and these tests read its files: change the two fixture commands, not the tests.
set(web_fixtures ${VIAFACE_TEST_FIXTURES}/web)
set(web_output ${CMAKE_BINARY_DIR}/test-output/web)
set(here ${CMAKE_CURRENT_SOURCE_DIR})

if(NOT VIAFACE_NODE)
  foreach(name fixture_glb fixture_page validate_glb viewer fixture_say_builtin validate_say_builtin viewer_say_builtin
               fixture_say_person validate_say_person viewer_say_person)
    # A bracket argument straight to add_test: in a variable, its ';' would split it into a list.
    add_test(NAME web.${name} COMMAND sh -c [=[
      why="Node.js was not found when CMake configured the tree (tools/setup.sh web installs it)"
      if [ -n "$VIAFACE_REQUIRE_ASSETS" ] && [ "$VIAFACE_REQUIRE_ASSETS" != 0 ]; then
        echo "FAILED: $why (VIAFACE_REQUIRE_ASSETS is set, so this is not skipped)"; exit 1
      fi
      echo "SKIPPED: $why"; exit 77]=])
    set_tests_properties(web.${name} PROPERTIES LABELS web SKIP_RETURN_CODE 77)
  endforeach()
  return()
endif()

add_executable(web_viewer_page web_viewer_page.cpp)
target_link_libraries(web_viewer_page PRIVATE render)
add_dependencies(web_viewer_page web_viewer)  # the bundle it inlines

add_test(NAME web.fixture_glb COMMAND ${VIAFACE_NODE} ${here}/make_test_glb.mjs ${web_fixtures})
set_tests_properties(web.fixture_glb PROPERTIES LABELS fixtures
                     FIXTURES_REQUIRED fixtures_cleared FIXTURES_SETUP web_glb)
add_test(NAME web.fixture_page
         COMMAND web_viewer_page ${web_fixtures}/test.glb ${web_fixtures}/test.wav "viaface test head"
                 ${web_fixtures}/test.html)
set_tests_properties(web.fixture_page PROPERTIES LABELS fixtures
                     FIXTURES_REQUIRED web_glb FIXTURES_SETUP web_page)

set(node_env "VIAFACE_NODE_MODULES=${VIAFACE_NODE_MODULES}")
add_test(NAME web.validate_glb COMMAND ${VIAFACE_NODE} ${here}/validate_glb.mjs ${web_fixtures}/test.glb)
set_tests_properties(web.validate_glb PROPERTIES LABELS web FIXTURES_REQUIRED web_glb
                     SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "${node_env}")
# Rest and open-vowel times of make_test_glb.mjs.
add_test(NAME web.viewer
         COMMAND ${VIAFACE_NODE} ${here}/viewer_test.mjs ${web_fixtures}/test.html
                 --rest 0.2 --open 1.0 --screenshots ${web_output})
set_tests_properties(web.viewer PROPERTIES LABELS web FIXTURES_REQUIRED web_page
                     SKIP_RETURN_CODE 77 TIMEOUT 180 ENVIRONMENT "${node_env}")

# Real exports, read by the same tests.
foreach(face builtin person)
  set(say ${web_fixtures}/say-${face})
  add_test(NAME web.fixture_say_${face} COMMAND ${here}/say_export.sh $<TARGET_FILE:viaface> ${face} ${say}.mp4)
  set_tests_properties(web.fixture_say_${face} PROPERTIES LABELS fixtures FIXTURES_REQUIRED fixtures_cleared
                       FIXTURES_SETUP web_say_${face} SKIP_RETURN_CODE 77 TIMEOUT 300
                       ENVIRONMENT "VIAFACE_CACHE=${VIAFACE_TEST_CACHE}")
  add_test(NAME web.validate_say_${face} COMMAND ${VIAFACE_NODE} ${here}/validate_glb.mjs ${say}.glb)
  set_tests_properties(web.validate_say_${face} PROPERTIES LABELS web FIXTURES_REQUIRED web_say_${face}
                       SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "${node_env}")
  add_test(NAME web.viewer_say_${face}
           COMMAND ${VIAFACE_NODE} ${here}/viewer_test.mjs ${say}.html --phones ${say}.TextGrid
                   --screenshots ${web_output} --prefix say-${face})
  set_tests_properties(web.viewer_say_${face} PROPERTIES LABELS web FIXTURES_REQUIRED web_say_${face}
                       SKIP_RETURN_CODE 77 TIMEOUT 240 ENVIRONMENT "${node_env}")
endforeach()
