# The hooke core as WebAssembly (configured by `emcmake cmake -S . -B build-wasm`; the root
# CMakeLists adds this folder under EMSCRIPTEN). Two outputs from one set of objects:
#   hooke_wasm.mjs + .wasm : ES6 module for the browser worker (bundled by Vite from web/src)
#   hooke_node.cjs + .wasm : CommonJS module for the node tests and benchmarks
# Determinism: -ffp-contract=off comes from the root; Eigen is scalar (EIGEN_DONT_VECTORIZE, root).

set(HOOKE_WASM_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/bindings.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/wasm_sim.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol_bridge.cpp)

set(HOOKE_WASM_COMPILE -O3 -msimd128 -fexceptions)
# The core is compiled with the same code-generation flags as the bindings.
target_compile_options(hooke_core PRIVATE -O3 -msimd128 -fexceptions)

set(HOOKE_WASM_LINK
  -O3 -msimd128 -fexceptions --bind
  -sALLOW_MEMORY_GROWTH=1 -sMODULARIZE=1 -sFILESYSTEM=0 -sASSERTIONS=0)

function(hooke_wasm_target name suffix)
  add_executable(${name} ${HOOKE_WASM_SOURCES})
  target_link_libraries(${name} PRIVATE hooke_core)
  target_compile_options(${name} PRIVATE ${HOOKE_WASM_COMPILE} ${HOOKE_WARNINGS})
  set_target_properties(${name} PROPERTIES SUFFIX ${suffix}
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/wasm)
  target_link_options(${name} PRIVATE ${HOOKE_WASM_LINK} ${ARGN})
endfunction()

# Browser: an ES module usable from the page and from workers (the app runs it in a Worker).
hooke_wasm_target(hooke_wasm .mjs -sEXPORT_ES6=1 -sEXPORT_NAME=createHooke -sENVIRONMENT=web,worker)
# Node: CommonJS for tests (`node --no-experimental-fetch`: Debian's emscripten 3.1.6 + node 20).
hooke_wasm_target(hooke_node .cjs -sEXPORT_NAME=createHooke -sENVIRONMENT=node)
