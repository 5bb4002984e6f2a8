# The Debian package and the server's documentation, checked against the built binaries and site.
#   server_docs   docs/server.md: options, defaults and every documented command line (label docs)
#   package_deb   scripts/package.sh, dpkg-deb inspection, install, run as the unit, remove, purge
#                 (label package; needs root, else skipped; leaves the machine as it was)
find_program(HOOKE_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HOOKE_PYTHON3 OR HOOKE_SANITIZE OR NOT TARGET hooke-server)
  return()
endif()
set(HOOKE_WEB_BUILD ${PROJECT_SOURCE_DIR}/build-wasm)

add_test(NAME server_docs COMMAND ${HOOKE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/server_docs_test.py
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${HOOKE_WEB_BUILD})
set_tests_properties(server_docs PROPERTIES LABELS docs FIXTURES_REQUIRED hooke_web TIMEOUT 300)

add_test(NAME package_deb COMMAND ${HOOKE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/package_test.py
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${HOOKE_WEB_BUILD})
set_tests_properties(package_deb PROPERTIES LABELS package FIXTURES_REQUIRED hooke_web TIMEOUT 900
                     SKIP_RETURN_CODE 77 RUN_SERIAL ON)
