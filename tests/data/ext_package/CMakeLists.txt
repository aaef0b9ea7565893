cmake_minimum_required(VERSION 3.18)
project(pd_ext_example LANGUAGES CXX)
find_package(parallel_dyn CONFIG REQUIRED)
parallel_dyn_add_extension(_gain_law DESTINATION pd_ext_example SOURCES pd_ext_example/gain_law.cpp)
