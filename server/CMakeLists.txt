# hooke-server: cpp-httplib (Debian's shared library, via pkg-config), Boost.Beast (header-only),
# SQLite. The Beast code is in ws_server.cpp only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Boost 1.74 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # libcrypto: SHA-256 of class teacher tokens (server/digest.cpp)

file(GLOB HOOKE_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM HOOKE_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

add_library(hooke_server_lib STATIC ${HOOKE_SERVER_SOURCES})
target_include_directories(hooke_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${PROJECT_SOURCE_DIR}/core/protocol)
target_link_libraries(hooke_server_lib PUBLIC hooke_core PkgConfig::HTTPLIB Boost::headers SQLite::SQLite3
                                              Threads::Threads CLI11::CLI11 OpenSSL::Crypto)
target_compile_definitions(hooke_server_lib PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)
target_compile_options(hooke_server_lib PRIVATE ${HOOKE_WARNINGS})

add_executable(hooke-server main.cpp)
target_link_libraries(hooke-server PRIVATE hooke_server_lib)
target_compile_options(hooke-server PRIVATE ${HOOKE_WARNINGS})

# Load benchmark clients (bench/load_*.cpp; not tests): built with the server they drive, unless
# -DHOOKE_BUILD_BENCH=OFF (the sanitizer pass of .ci/run).
foreach(bench load_class load_sessions load_attack)
  if(HOOKE_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/${bench}.cpp)
    add_executable(hooke_${bench} ${PROJECT_SOURCE_DIR}/bench/${bench}.cpp)
    target_link_libraries(hooke_${bench} PRIVATE hooke_core Boost::headers Threads::Threads)
    target_include_directories(hooke_${bench} PRIVATE ${PROJECT_SOURCE_DIR}/tests
                                                      ${PROJECT_SOURCE_DIR}/bench/load)
    target_compile_definitions(hooke_${bench} PRIVATE HOOKE_SERVER_BIN="$<TARGET_FILE:hooke-server>"
                                                      HOOKE_TEST_TMP="${CMAKE_BINARY_DIR}/bench-tmp")
    target_compile_options(hooke_${bench} PRIVATE ${HOOKE_WARNINGS})
    add_dependencies(hooke_${bench} hooke-server)
  endif()
endforeach()
