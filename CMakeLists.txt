cmake_minimum_required(VERSION 3.25)
project(navforge VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compile

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Unity builds: a library's sources (and the tests') compile as a few files of up to 8 sources
# each. libtorch's templates are instantiated once per compiled file, and that, not parsing (the
# precompiled header below does that once), is most of a file's time: five of the test files took
# 176 s of CPU apart and 59 s as one. -DCMAKE_UNITY_BUILD=OFF for a quicker edit-compile loop.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8 CACHE STRING "sources per unity file")
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # The sloppiness lets ccache cache the files that use the precompiled libtorch header.
  set(CMAKE_CXX_COMPILER_LAUNCHER env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE_PROGRAM})
endif()
# -Wno-restrict: GCC 12 warns falsely on std::string appends (GCC bug 105651).
add_compile_options(-Wall -Wextra $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
# The fuzz build (tests/fuzz, `make fuzz`): clang, every library with AddressSanitizer, UBSan and
# libFuzzer's coverage; only the fuzz targets are built there.
option(NAVFORGE_FUZZ "build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(NAVFORGE_FUZZ)
  # -O1 and line tables only (libFuzzer's usual flags; after the build type's -O2 -g, so they win):
  # the fuzz build is on make test's critical path, and stack traces need no more.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -O1 -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()
# Where the fuzz build is (the Makefile sets it): the tests then fuzz each target a few seconds.
set(NAVFORGE_FUZZ_BUILD "" CACHE PATH "a fuzz build (NAVFORGE_FUZZ=ON) whose targets ctest's fuzz_smoke runs")
# All executables in one place: build/bin/sample-paths, build/bin/navforge_tests, ...
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(simdjson REQUIRED)
# libtorch (speaker, pre-training); found here so its imported targets are seen by tests too.
find_package(Torch REQUIRED)
# OpenCV: core/imgproc/imgcodecs for images (views, report), dnn for featurize's network only;
# HDF5 for the feature-store's HDF5 format only (features/). Found here for the same reason.
# Eigen: the geometry (vectors, rotations, camera poses: sampler/geometry.h) everywhere.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(HDF5 REQUIRED COMPONENTS C)

enable_testing()

# libtorch's headers take ~20 s to parse per source file on a 2-core machine; every target that
# compiles against them reuses one precompiled copy (navforge_nn's, nn/CMakeLists.txt).
function(navforge_use_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM navforge_nn)
endfunction()

# What `cmake --install` puts where (docs/install.md): tools in bin/, static libraries in lib/,
# public headers in include/navforge/, the CMake package in lib/cmake/navforge/.
include(GNUInstallDirs)
set(NAVFORGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/navforge)
# `tools`: every command-line tool and the Python module; what `make demo` builds (no tests).
add_custom_target(tools)

# navforge_library(TARGET): a library of the CMake package, navforge::<TARGET without navforge_>,
# installed with the public headers of its folder (include/navforge/<folder>/).
function(navforge_library target)
  string(REGEX REPLACE "^navforge_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS ${target} EXPORT navforge ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  get_directory_property(headers_installed NAVFORGE_HEADERS_INSTALLED)
  if(NOT headers_installed AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set_directory_properties(PROPERTIES NAVFORGE_HEADERS_INSTALLED ON)
  endif()
endfunction()

# navforge_tool(NAME SOURCE LIBRARY... [TORCH]): a command-line tool, built into build/bin,
# installed into bin/, part of `tools`; TORCH reuses the precompiled libtorch header.
function(navforge_tool name source)
  set(libraries ${ARGN})
  list(REMOVE_ITEM libraries TORCH)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${libraries})
  if("TORCH" IN_LIST ARGN)
    navforge_use_torch_pch(${name})
  endif()
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  add_dependencies(tools ${name})
endfunction()

# Python: Debian's python3 (the interpreter the tests and users run), not another one on PATH;
# pybind11 for navforge_sim (sim/) and the fuzzer that embeds it (tests/fuzz).
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

add_subdirectory(formats)
add_subdirectory(dist)
add_subdirectory(sampler)
add_subdirectory(common)
add_subdirectory(features)
add_subdirectory(views)
add_subdirectory(nn)  # before featurize, whose ResNets run on libtorch
add_subdirectory(featurize)
add_subdirectory(sim)
add_subdirectory(nav)
add_subdirectory(mesh)
add_subdirectory(world)
add_subdirectory(speaker)
add_subdirectory(follower)
add_subdirectory(corpus)
add_subdirectory(pipeline)
add_subdirectory(pretrain)
add_subdirectory(report)
add_subdirectory(tests)
if(NAVFORGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(benchmarks)
add_subdirectory(packaging)
