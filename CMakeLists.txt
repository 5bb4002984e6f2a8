cmake_minimum_required(VERSION 3.20)
project(hooke VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HOOKE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(HOOKE_BUILD_TESTS "Build the doctest suites" ON)
option(HOOKE_BUILD_BENCH "Build the benchmarks" ON)
option(HOOKE_FUZZ "Build libFuzzer harnesses (clang only)" OFF)
option(HOOKE_CORE_ONLY "Developer builds: skip the server, the web and the accuracy test suites" OFF)

# Determinism: native and wasm must agree bit for bit (ARCHITECTURE "Determinism by construction").
# No -ffast-math, no -march=native; no fused multiply-add contraction anywhere.
add_compile_options(-ffp-contract=off)
# Eigen's vectorised reductions change the summation order between SSE2 and wasm: keep it scalar.
add_compile_definitions(EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)
set(HOOKE_WARNINGS -Wall -Wextra -Wpedantic)

if(HOOKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)

# ---- core: the simulation library (no I/O but JSON text; builds native and wasm) ----
file(GLOB_RECURSE HOOKE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_library(hooke_core STATIC ${HOOKE_CORE_SOURCES})
target_include_directories(hooke_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(hooke_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(hooke_core PRIVATE ${HOOKE_WARNINGS})
# Extra flags for the core alone, after the build type's: .ci/run's sanitizer pass compiles the
# front ends and tests at -O0 (quick to compile) and the core, where the tests spend their time, at -O1.
set(HOOKE_CORE_FLAGS "" CACHE STRING "extra compile options for hooke_core only (e.g. -O1)")
if(HOOKE_CORE_FLAGS)
  separate_arguments(HOOKE_CORE_FLAGS_LIST UNIX_COMMAND "${HOOKE_CORE_FLAGS}")
  target_compile_options(hooke_core PRIVATE ${HOOKE_CORE_FLAGS_LIST})
endif()
target_compile_definitions(hooke_core PUBLIC HOOKE_VERSION="${PROJECT_VERSION}"
                           HOOKE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(EMSCRIPTEN)
  # The browser and node modules of the core (web/wasm).
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/web/wasm/CMakeLists.txt)
    add_subdirectory(web/wasm)
  endif()
  return()
endif()

# ---- the hooke command-line tool ----
# Command lines (hooke and hooke-server) are parsed with CLI11 (Debian libcli11-dev, header-only).
find_package(CLI11 2.1 REQUIRED CONFIG)
file(GLOB HOOKE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(hooke ${HOOKE_CLI_SOURCES})
target_link_libraries(hooke PRIVATE hooke_core CLI11::CLI11)

target_compile_options(hooke PRIVATE ${HOOKE_WARNINGS})

# ---- server ----
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt AND NOT HOOKE_CORE_ONLY)
  add_subdirectory(server)
endif()

# ---- tests ----
if(HOOKE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- benchmarks ----
if(HOOKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(HOOKE_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
