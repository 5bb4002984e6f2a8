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
# hooke_browser_suite(NAME file.test.mjs [TIMEOUT s] [LABELS ...] [SERVER] [SHOTS]): one browser suite,
# run by node's test runner after web_build, alone (RUN_SERIAL), labels "web;slow" plus LABELS.
# SERVER passes the test hooke-server (HOOKE_SERVER), SHOTS the screenshot folder (HOOKE_SHOTS).
function(hooke_browser_suite name file)
  cmake_parse_arguments(ARG "SERVER;SHOTS" "TIMEOUT" "LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set(env "HOOKE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "HOOKE_WEB_DIR=${PROJECT_SOURCE_DIR}/web" "HOOKE_SITE=${HOOKE_WEB_BUILD}/site")
  if(ARG_SERVER)
    list(APPEND env "HOOKE_SERVER=${HOOKE_WEB_SERVER}")
  endif()
  if(ARG_SHOTS)
    list(APPEND env "HOOKE_SHOTS=${HOOKE_WEB_BUILD}/screenshots")
  endif()
  list(APPEND env "TMPDIR=${HOOKE_WEB_TMP}")
  set(labels web slow ${ARG_LABELS})
  add_test(NAME ${name} COMMAND ${HOOKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED hooke_web TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ON
    LABELS "${labels}" ENVIRONMENT "${env}")
endfunction()

hooke_browser_suite(web_browser browser.test.mjs TIMEOUT 1500 SERVER SHOTS)

# The class dashboard (tests/web/class_dashboard.test.mjs): teacher and two students, one test.
hooke_browser_suite(web_dashboard class_dashboard.test.mjs TIMEOUT 300 SERVER SHOTS)
# web_reconnect (labels web, slow): the page reconnects by itself into its class or private session
hooke_browser_suite(web_reconnect reconnect.test.mjs TIMEOUT 300 SERVER)

# The hands-on tools (drag, bulk edits, readouts, steps, rates, history scrubber, snapshots, build,
# planes, keyboard drag, the comparison's rate, the stroboscope): one page, many checks.
hooke_browser_suite(web_interact interact.test.mjs SHOTS)
# web_a11y (labels web, slow): axe-core WCAG 2.2 A/AA on every lesson and theme, keyboard-only use
# (with a test hooke-server for the class), live region and description, strain palette under
# colour-vision deficiency, layouts at tablet / Chromebook / phone sizes and 200 % zoom, embed mode
hooke_browser_suite(web_a11y a11y.test.mjs TIMEOUT 900 SERVER SHOTS)
# web_plots_files: lesson sliders, plot builder, spin blur, scene files, the server's lessons
hooke_browser_suite(web_plots_files plots_files.test.mjs SERVER)
# web_i18n: the page's languages (labels web, slow): string tables, ?lang= and the picker, no English
# left on the Spanish page for the translated lessons, the core's coded messages in Spanish
hooke_browser_suite(web_i18n i18n.test.mjs SHOTS)
