# A C++ project outside navforge that uses its installed CMake package (tests/install/test_install.py
# builds it against an install tree): find_package(navforge) and one imported library.
cmake_minimum_required(VERSION 3.25)
project(navforge_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(navforge 0.1 REQUIRED)
add_executable(graph-diameter graph_diameter.cpp)
target_link_libraries(graph-diameter PRIVATE navforge::sampler)
