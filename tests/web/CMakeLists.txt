# Browser-app tests, registered with the native build's ctest:
#   web_build       fixture (label web): scripts/build-web.sh (wasm core with emcmake + Vite site), idempotent
#   web_wasm_hash   node (label web): wasm state hash == native `hooke hash` after 20,000 steps, every lesson
#   web_browser     Debian chromium via npm playwright-core (labels web, slow): what a user sees
#                   per lesson (plot pixels, numbers, body in view), edits, advisor/rewind,
#                   share link, remote mode and class mode against a test hooke-server
# Label "open": browser suites of work in progress that do not pass yet (README "Tests"); the
# README's test command leaves them out, `ctest -L open` runs them.
set(HOOKE_WEB_BUILD ${PROJECT_SOURCE_DIR}/build-wasm)
set(HOOKE_WEB_TMP ${HOOKE_WEB_BUILD}/tmp)
file(MAKE_DIRECTORY ${HOOKE_WEB_TMP})

find_program(HOOKE_NODE node REQUIRED)

add_test(NAME web_build COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build-web.sh)
set_tests_properties(web_build PROPERTIES FIXTURES_SETUP hooke_web TIMEOUT 1200 LABELS web)

add_test(NAME web_wasm_hash
  COMMAND ${HOOKE_NODE} --no-experimental-fetch --test ${CMAKE_CURRENT_SOURCE_DIR}/wasm_hash.test.cjs)
set_tests_properties(web_wasm_hash PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 600 LABELS web ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_CLI=$<TARGET_FILE:hooke>;HOOKE_WASM_NODE=${HOOKE_WEB_BUILD}/wasm/hooke_node.cjs;TMPDIR=${HOOKE_WEB_TMP}")

set(HOOKE_WEB_SERVER "")
if(TARGET hooke-server)
  set(HOOKE_WEB_SERVER "$<TARGET_FILE:hooke-server>")
endif()
add_test(NAME web_browser COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/browser.test.mjs)
set_tests_properties(web_browser PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 1500 RUN_SERIAL ON LABELS "web;slow" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SERVER=${HOOKE_WEB_SERVER};HOOKE_SHOTS=${HOOKE_WEB_BUILD}/screenshots;TMPDIR=${HOOKE_WEB_TMP}")

# The class dashboard (tests/web/class_dashboard.test.mjs): teacher and two students, one test.
add_test(NAME web_dashboard COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/class_dashboard.test.mjs)
set_tests_properties(web_dashboard PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 300 RUN_SERIAL ON LABELS "web;slow;open" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SERVER=${HOOKE_WEB_SERVER};HOOKE_SHOTS=${HOOKE_WEB_BUILD}/screenshots;TMPDIR=${HOOKE_WEB_TMP}")
# web_reconnect (labels web, slow): the page reconnects by itself into its class or private session
add_test(NAME web_reconnect COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/reconnect.test.mjs)
set_tests_properties(web_reconnect PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 300 RUN_SERIAL ON LABELS "web;slow" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SERVER=${HOOKE_WEB_SERVER};TMPDIR=${HOOKE_WEB_TMP}")

# The hands-on tools (drag, bulk edits, readouts, steps, rates, history scrubber, snapshots, build,
# planes): one page, many checks (about a minute on an idle machine).
add_test(NAME web_interact COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/interact.test.mjs)
set_tests_properties(web_interact PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 600 RUN_SERIAL ON LABELS "web;slow;open" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SHOTS=${HOOKE_WEB_BUILD}/screenshots;TMPDIR=${HOOKE_WEB_TMP}")
# web_a11y (labels web, slow): axe-core WCAG 2.2 A/AA on every lesson and theme, keyboard-only use
# (with a test hooke-server for the class), live region and description, strain palette under
# colour-vision deficiency, layouts at tablet / Chromebook / phone sizes and 200 % zoom, embed mode
add_test(NAME web_a11y COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/a11y.test.mjs)
set_tests_properties(web_a11y PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 600 RUN_SERIAL ON LABELS "web;slow;open" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SERVER=${HOOKE_WEB_SERVER};HOOKE_SHOTS=${HOOKE_WEB_BUILD}/screenshots;TMPDIR=${HOOKE_WEB_TMP}")
# web_plots_files: lesson sliders, plot builder, spin blur, scene files, the server's lessons
add_test(NAME web_plots_files COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/plots_files.test.mjs)
set_tests_properties(web_plots_files PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 600 RUN_SERIAL ON LABELS "web;slow;open" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SERVER=${HOOKE_WEB_SERVER};TMPDIR=${HOOKE_WEB_TMP}")
# web_i18n: the page's languages (labels web, slow): string tables, ?lang= and the picker, no English
# left on the Spanish page for the translated lessons, the core's coded messages in Spanish
add_test(NAME web_i18n COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/i18n.test.mjs)
set_tests_properties(web_i18n PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT 600 RUN_SERIAL ON LABELS "web;slow;open" ENVIRONMENT
  "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web;HOOKE_SITE=${HOOKE_WEB_BUILD}/site;HOOKE_SHOTS=${HOOKE_WEB_BUILD}/screenshots;TMPDIR=${HOOKE_WEB_TMP}")
