# parallel_dyn's CMake package: what a package needs to build a compiled module that plugs into
# parallel_dyn's simulator (a plant family, a compiled law), against the Pinocchio that Python imports.
#
# parallel_dyn's own build includes this file; a user's package finds it with
#   find_package(parallel_dyn CONFIG REQUIRED)
# (scikit-build-core puts it on CMAKE_PREFIX_PATH through parallel_dyn's `cmake.prefix` entry point when
# parallel_dyn is one of the package's build requirements), then declares its module:
#   parallel_dyn_add_extension(_mine DESTINATION mypkg SOURCES mine.cpp)
# and registers it in Python: `native.register_extension("mypkg._mine")`.
include_guard(GLOBAL)

if(NOT DEFINED PARALLEL_DYN_NATIVE_DIR)  # an installed parallel_dyn: its core headers beside this file
  get_filename_component(PARALLEL_DYN_NATIVE_DIR "${CMAKE_CURRENT_LIST_DIR}/../native" ABSOLUTE)
endif()

find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)

# The pin wheel installs Pinocchio, Boost, Eigen and coal under site-packages/cmeel.prefix, each with its
# CMake configuration; `python -m cmeel cmake` names that prefix.
if(NOT DEFINED PARALLEL_DYN_CMEEL_PREFIX)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                  OUTPUT_VARIABLE PARALLEL_DYN_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE _pd_cmeel)
  if(NOT _pd_cmeel EQUAL 0 OR PARALLEL_DYN_CMEEL_PREFIX STREQUAL "")
    message(FATAL_ERROR "parallel_dyn: `${Python_EXECUTABLE} -m cmeel cmake` failed: the build needs the `pin` "
                        "wheel (Pinocchio 4) installed for this Python (it is a build requirement in pyproject.toml)")
  endif()
  string(REPLACE ":" ";" PARALLEL_DYN_CMEEL_PREFIX "${PARALLEL_DYN_CMEEL_PREFIX}")
endif()
foreach(_pd_p IN LISTS PARALLEL_DYN_CMEEL_PREFIX)
  if(EXISTS "${_pd_p}/lib/cmake/pinocchio")
    set(_pd_prefix "${_pd_p}")
    break()
  endif()
endforeach()
if(NOT DEFINED _pd_prefix)
  message(FATAL_ERROR "parallel_dyn: no lib/cmake/pinocchio under ${PARALLEL_DYN_CMEEL_PREFIX} (the `pin` wheel, "
                      "4.x, must be installed for ${Python_EXECUTABLE})")
endif()
# A build folder kept between `pip install -e .` runs sees a new temporary build environment each time.
# The prefix is reached through a link in the build folder, so that the compile commands stay the same;
# with the dependency files leaving out system headers (-MMD, CMakeLists.txt), only edited sources are
# recompiled. The versions the headers come from are compile definitions (parallel_dyn_add_extension),
# so another Pinocchio, Boost or Eigen recompiles everything.
set(_pd_link "${CMAKE_BINARY_DIR}/cmeel.prefix")
file(REMOVE "${_pd_link}")
file(CREATE_LINK "${_pd_prefix}" "${_pd_link}" SYMBOLIC)
list(PREPEND CMAKE_PREFIX_PATH "${_pd_link}")

find_package(pinocchio 4 CONFIG QUIET)
if(NOT pinocchio_FOUND)  # its configuration found, but a dependency of it missing, or another version
  message(FATAL_ERROR "parallel_dyn: Pinocchio 4's CMake configuration under ${_pd_prefix} did not load: "
                      "${pinocchio_NOT_FOUND_MESSAGE} (the build environment needs the `libpinocchio` wheel 4.x, "
                      "`cmeel-urdfdom-headers` and `cmeel-eigen`: parallel_dyn's build requirements)")
endif()
# Boost.Python of this Python (Boost's CMake configuration picks the variant by Boost_PYTHON_VERSION)
set(Boost_PYTHON_VERSION "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
set(Boost_USE_DEBUG_RUNTIME OFF)  # the wheel ships the release variant only
find_package(boost_python CONFIG QUIET)
if(NOT TARGET Boost::python)
  message(FATAL_ERROR "parallel_dyn: Boost.Python for Python ${Boost_PYTHON_VERSION} was not found under "
                      "${PARALLEL_DYN_CMEEL_PREFIX} (it comes with the `cmeel-boost` wheel that `pin` depends on)")
endif()

# parallel_dyn_add_extension(NAME DESTINATION DIR SOURCES src... [TOGETHER src...] [HASHED file...])
# A Python extension module NAME (its sources define BOOST_PYTHON_MODULE(NAME)) installed in DIR (a
# package folder relative to site-packages), linked to libpinocchio_default, with the core headers
# (law.hpp, stepper.hpp, ...) on its include path. TOGETHER: short sources compiled as one (a unity
# build: Pinocchio's and Boost.Python's headers are parsed once for them, several seconds each). Beside it, NAME.build.json records the Pinocchio it
# was compiled against and a hash of its sources and headers (HASHED: more files in that hash), which
# parallel_dyn.native checks when it loads it, so an edited source or another Pinocchio is reported
# instead of running a stale module.
function(parallel_dyn_add_extension name)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "DESTINATION" "SOURCES;TOGETHER;HASHED")
  if(NOT ARG_DESTINATION OR NOT (ARG_SOURCES OR ARG_TOGETHER))
    message(FATAL_ERROR "parallel_dyn_add_extension(${name}): DESTINATION and SOURCES are required")
  endif()
  Python_add_library(${name} MODULE WITH_SOABI ${ARG_SOURCES} ${ARG_TOGETHER})
  if(ARG_TOGETHER)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
    set_source_files_properties(${ARG_TOGETHER} TARGET_DIRECTORY ${name} PROPERTIES UNITY_GROUP "${name}_together")
  endif()
  target_link_libraries(${name} PRIVATE pinocchio::pinocchio_default Boost::python)
  target_include_directories(${name} PRIVATE "${PARALLEL_DYN_NATIVE_DIR}")
  target_compile_features(${name} PRIVATE cxx_std_17)
  # No -march: Eigen's alignment must stay that of the wheel (16 bytes), or the Model handed over from
  # Python would be read with the wrong layout.
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_compile_definitions(${name} PRIVATE "PARALLEL_DYN_BUILT_AGAINST=pinocchio-${pinocchio_VERSION}/boost-${Boost_VERSION}/eigen-${Eigen3_VERSION}")
  # The libraries of the cmeel prefix, found relative to the installed module (site-packages/cmeel.prefix/lib).
  string(REGEX MATCHALL "[^/]+" _parts "${ARG_DESTINATION}")
  list(LENGTH _parts _depth)
  string(REPEAT "/.." ${_depth} _up)
  # (default visibility: the extensions' classes derive from the core module's, across the modules)
  set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN${_up}/cmeel.prefix/lib")
  install(TARGETS ${name} LIBRARY DESTINATION "${ARG_DESTINATION}")

  # The build record (read by parallel_dyn.native.build_record): Pinocchio's version, the sources' hash.
  set(_files ${ARG_SOURCES} ${ARG_TOGETHER} ${ARG_HASHED})
  file(GLOB _core_headers "${PARALLEL_DYN_NATIVE_DIR}/*.hpp")
  list(APPEND _files ${_core_headers})
  list(REMOVE_DUPLICATES _files)
  # each file by its path relative to the module's package folder in the source tree (the folder of the
  # installed package in an editable install, and in a wheel, which ships the sources)
  set(_pkg "${CMAKE_SOURCE_DIR}/${ARG_DESTINATION}")
  set(_listing "")
  set(_names "")
  foreach(f IN LISTS _files)
    get_filename_component(f "${f}" ABSOLUTE)
    file(SHA256 "${f}" _h)
    file(RELATIVE_PATH _rel "${_pkg}" "${f}")
    string(APPEND _listing "${_rel} ${_h}\n")
    list(APPEND _names "\"${_rel}\"")
  endforeach()
  list(JOIN _names ", " _names)
  string(SHA256 _hash "${_listing}")
  set(_record "${CMAKE_CURRENT_BINARY_DIR}/${name}.build.json")
  file(WRITE "${_record}" "{\"module\": \"${name}\", \"pinocchio\": \"${pinocchio_VERSION}\", \"sources_sha256\": \"${_hash}\", \"files\": [${_names}]}\n")
  install(FILES "${_record}" DESTINATION "${ARG_DESTINATION}")
  # configure again when a hashed file changes, so the record never lags the module
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_files})
endfunction()
