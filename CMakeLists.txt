# The compiled part of parallel_dyn, built by scikit-build-core at `pip install` (pyproject.toml): the core
# module, the closed-chain plant's, and every case package's (parallel_dyn/cases/*/CMakeLists.txt).
cmake_minimum_required(VERSION 3.18)
project(parallel_dyn LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Dependency files without system headers (the cmeel prefix's): see parallel_dynConfig.cmake
set(CMAKE_DEPFILE_FLAGS_CXX "-MMD -MT <DEP_TARGET> -MF <DEP_FILE>")
set(PARALLEL_DYN_NATIVE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/parallel_dyn/native")
include(parallel_dyn/cmake/parallel_dynConfig.cmake)

add_subdirectory(parallel_dyn/native)

# Case packages: each folder with a CMakeLists.txt declares its own modules.
file(GLOB case_lists CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/parallel_dyn/cases/*/CMakeLists.txt")
foreach(list IN LISTS case_lists)
  get_filename_component(dir "${list}" DIRECTORY)
  add_subdirectory("${dir}")
endforeach()
