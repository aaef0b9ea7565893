"""parallel_dyn's CMake package (parallel_dynConfig.cmake): found by a package that builds C++ against
parallel_dyn through the `cmake.prefix` entry point (scikit-build-core) or `CMAKE_PREFIX_PATH` set to
`python -c "import parallel_dyn.cmake as c; print(c.__path__[0])"`."""
