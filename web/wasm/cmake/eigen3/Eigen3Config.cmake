# Eigen3 for the emscripten build: Debian's header-only Eigen, as -isystem /usr/include/eigen3 only.
# (Debian's own config cannot be used under emcmake: the toolchain confines find_package to the
# emscripten sysroot, and adding /usr/include would shadow emscripten's libc headers.)
set(Eigen3_FOUND TRUE)
set(EIGEN3_VERSION_STRING 3.4.0)
set(Eigen3_VERSION 3.4.0)
if(NOT TARGET Eigen3::Eigen)
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include/eigen3)
endif()
