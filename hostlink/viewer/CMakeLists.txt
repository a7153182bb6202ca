# vigil-view: the live (and replay) viewer. An HTTP + WebSocket server (Boost.Beast) on a DDS
# participant with the read-only viewer identity, and the three.js page bundled by esbuild
# (npm, pinned by web/package-lock.json) into ${CMAKE_BINARY_DIR}/share/vigil/web.
find_package(Boost 1.74 REQUIRED)
find_package(PNG REQUIRED)
add_library(vigil_viewer STATIC
  src/feed.cpp
  src/json.cpp
  src/replay.cpp
  src/replay_root.cpp
  src/server.cpp
)
add_library(vigil::viewer ALIAS vigil_viewer)
target_include_directories(vigil_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# vigil::text: the run's CSV traces and the run list's HTML escaping (--replay).
target_link_libraries(vigil_viewer PUBLIC vigil::wire vigil::protocol vigil::cell vigil::geometry vigil::core
                                          vigil::link_options Boost::boost nlohmann_json::nlohmann_json
                                          Threads::Threads
                                   PRIVATE vigil::text)
vigil_target_defaults(vigil_viewer)

add_executable(vigil-view
  app/main.cpp
)
target_link_libraries(vigil-view PRIVATE vigil::viewer)
vigil_target_defaults(vigil-view)

# The page: npm ci (exact versions of the lock file) in the build tree, then esbuild.
find_program(VIGIL_NPM npm)
if(NOT VIGIL_NPM)
  message(FATAL_ERROR "npm not found: vigil-view's page is bundled with esbuild from npm (./vigil deps installs nodejs)")
endif()
set(VIGIL_WEB_SRC ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(VIGIL_WEB_NPM ${CMAKE_BINARY_DIR}/viewer-npm)
set(VIGIL_WEB_OUT ${CMAKE_BINARY_DIR}/share/vigil/web)
set(VIGIL_WEB_JS
  ${VIGIL_WEB_SRC}/src/main.js
)
add_custom_command(
  OUTPUT ${VIGIL_WEB_NPM}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VIGIL_WEB_NPM}
  COMMAND ${CMAKE_COMMAND} -E copy ${VIGIL_WEB_SRC}/package.json ${VIGIL_WEB_SRC}/package-lock.json ${VIGIL_WEB_NPM}/
  COMMAND ${VIGIL_NPM} ci --prefix ${VIGIL_WEB_NPM} --no-audit --no-fund --loglevel=error
  DEPENDS ${VIGIL_WEB_SRC}/package.json ${VIGIL_WEB_SRC}/package-lock.json
  COMMENT "npm ci for the vigil-view page (three.js, esbuild)"
  VERBATIM)
add_custom_command(
  OUTPUT ${VIGIL_WEB_OUT}/app.js ${VIGIL_WEB_OUT}/index.html
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VIGIL_WEB_OUT}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${VIGIL_WEB_NPM}/node_modules
          ${VIGIL_WEB_NPM}/node_modules/.bin/esbuild ${VIGIL_WEB_SRC}/src/main.js --bundle --minify
          --format=iife --target=es2020 --log-level=warning --outfile=${VIGIL_WEB_OUT}/app.js
  COMMAND ${CMAKE_COMMAND} -E copy ${VIGIL_WEB_SRC}/index.html ${VIGIL_WEB_OUT}/index.html
  DEPENDS ${VIGIL_WEB_NPM}/node_modules/.package-lock.json ${VIGIL_WEB_JS} ${VIGIL_WEB_SRC}/index.html
  COMMENT "Bundling the vigil-view page into ${VIGIL_WEB_OUT}"
  VERBATIM)
add_custom_target(vigil_view_web ALL DEPENDS ${VIGIL_WEB_OUT}/app.js ${VIGIL_WEB_OUT}/index.html)
add_dependencies(vigil-view vigil_view_web)

# Installed by packaging/CMakeLists.txt like the build tree: <prefix>/bin/vigil-view finds
# <prefix>/share/vigil/web.
