# libFuzzer harnesses (configure with CXX=clang++ -DHOOKE_FUZZ=ON; fuzz/run.sh does it).
# The core is rebuilt with the same sanitizers so the whole path is instrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HOOKE_FUZZ needs clang (CXX=clang++)")
endif()
set(HOOKE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -gline-tables-only)
target_compile_options(hooke_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                                          -fno-omit-frame-pointer -gline-tables-only)
foreach(h fuzz_scene fuzz_controller fuzz_entry)
  add_executable(${h} ${CMAKE_CURRENT_SOURCE_DIR}/${h}.cpp)
  target_link_libraries(${h} PRIVATE hooke_core)
  target_compile_options(${h} PRIVATE ${HOOKE_FUZZ_FLAGS})
  target_link_options(${h} PRIVATE ${HOOKE_FUZZ_FLAGS})
endforeach()
# The HTTP front's head check is pure code in the server folder: compiled into the harness.
target_sources(fuzz_entry PRIVATE ${PROJECT_SOURCE_DIR}/server/http_head.cpp)
target_include_directories(fuzz_entry PRIVATE ${PROJECT_SOURCE_DIR}/server)
