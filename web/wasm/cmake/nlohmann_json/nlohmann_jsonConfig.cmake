# nlohmann_json for the emscripten build: Debian's header-only library without putting /usr/include
# on the include path (it would shadow emscripten's libc headers). A folder in the build tree holds
# only a link to /usr/include/nlohmann.
set(nlohmann_json_FOUND TRUE)
set(nlohmann_json_VERSION 3.11.2)
set(_hooke_nl_dir ${CMAKE_BINARY_DIR}/nlohmann_include)
if(NOT EXISTS ${_hooke_nl_dir}/nlohmann)
  file(MAKE_DIRECTORY ${_hooke_nl_dir})
  file(CREATE_LINK /usr/include/nlohmann ${_hooke_nl_dir}/nlohmann SYMBOLIC)
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  set_target_properties(nlohmann_json::nlohmann_json PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_hooke_nl_dir})
endif()
