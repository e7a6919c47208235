# The map viewer (`robohop serve`): a JSON API over the map (viewer_api, no
# HTTP types) behind cpp-httplib (http_server.cc, the one TU including
# httplib.h), and the page in web/ embedded as bytes at build time.
set(ROBOHOP_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(ROBOHOP_WEB_FILES index.html viewer.css viewer.js)
set(web_sources)
foreach(f IN LISTS ROBOHOP_WEB_FILES)
  list(APPEND web_sources ${ROBOHOP_WEB_DIR}/${f})
endforeach()
set(web_cc ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc)
add_custom_command(
  OUTPUT ${web_cc}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${web_cc} -DBASE=${ROBOHOP_WEB_DIR} "-DFILES=${ROBOHOP_WEB_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${web_sources} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding the viewer's page (web/)"
  VERBATIM)

robohop_module(NAME server
  SOURCES viewer_api.cc http_server.cc ${web_cc}
  DEPS robohop_core robohop_storage robohop_planning robohop_mapping robohop_localization
       robohop_visualization robohop_report robohop_httplib nlohmann_json::nlohmann_json fmt::fmt
  TESTS viewer_api_test.cc
  TEST_DEPS robohop_simulation)

# Against a running `robohop serve` (started and stopped by the tests): the
# API from Python, the page in headless Chromium from Node.js (puppeteer-core,
# installed by scripts/install_deps.sh with `npm ci --prefix web/test`;
# skipped with a message when Node, its modules or Chromium are missing).
if(ROBOHOP_BUILD_TESTS)
  # serve_query_test: /api/query with the tiny test CLIP model, skipped
  # (exit 77) when that model is absent (a build without libtorch).
  add_test(NAME serve_api_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_api_test.py $<TARGET_FILE:robohop>
                   ${ROBOHOP_TEST_MODELS_DIR})
  add_test(NAME serve_query_test
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_api_test.py $<TARGET_FILE:robohop>
                   ${ROBOHOP_TEST_MODELS_DIR} --query)
  set_tests_properties(serve_api_test serve_query_test PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  find_program(ROBOHOP_NODE node)
  if(ROBOHOP_NODE)
    add_test(NAME viewer_browser_test
             COMMAND ${ROBOHOP_NODE} ${ROBOHOP_WEB_DIR}/test/viewer_browser_test.mjs $<TARGET_FILE:robohop>
                     --screenshot ${PROJECT_BINARY_DIR}/viewer_screenshot.png --models ${ROBOHOP_TEST_MODELS_DIR})
  else()
    add_test(NAME viewer_browser_test
             COMMAND sh -c "echo 'SKIP: no node (Node.js) found; install it with scripts/install_deps.sh'; exit 77")
  endif()
  set_tests_properties(viewer_browser_test PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
