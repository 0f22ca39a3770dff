# The browser viewer's script (render/web_viewer.h inlines it in each `--also web` page): `npm ci`
# of package-lock.json in build/web/, then web/build.mjs bundles src/viewer.js with three.js into
# build/web/viewer.bundle.js. Target web_viewer, part of `all`; needs Node.js and npm
# (tools/setup.sh installs them), and the npm registry or ~/.npm's cache the first time.
find_program(VIAFACE_NODE node)
find_program(VIAFACE_NPM npm)
set(VIAFACE_WEB_DIR ${CMAKE_BINARY_DIR}/web)
set(VIAFACE_NODE_MODULES ${VIAFACE_WEB_DIR}/node_modules PARENT_SCOPE)
if(NOT VIAFACE_NODE OR NOT VIAFACE_NPM)
  message(STATUS "Node.js or npm not found: the web viewer is not built (tools/setup.sh web installs them)")
  return()
endif()

set(stamp ${VIAFACE_WEB_DIR}/npm-ci.stamp)
add_custom_command(
  OUTPUT ${stamp}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${VIAFACE_WEB_DIR}
  # --ignore-scripts: esbuild's postinstall only re-checks its binary, which the lock's
  # @esbuild/linux-x64 package brings; --prefer-offline: ~/.npm's cache before the registry.
  COMMAND ${VIAFACE_NPM} ci --ignore-scripts --prefer-offline --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
  WORKING_DIRECTORY ${VIAFACE_WEB_DIR}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci: the web viewer's packages (web/package-lock.json) in build/web"
  VERBATIM)

file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
set(bundle ${VIAFACE_WEB_DIR}/viewer.bundle.js)
add_custom_command(
  OUTPUT ${bundle}
  COMMAND ${VIAFACE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
          --modules ${VIAFACE_WEB_DIR}/node_modules --out ${bundle}
  DEPENDS ${stamp} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${viewer_sources}
  COMMENT "Bundling the web viewer (web/src/viewer.js, three.js) into build/web/viewer.bundle.js"
  VERBATIM)
add_custom_target(web_viewer ALL DEPENDS ${bundle})
