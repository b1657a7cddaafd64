# The simulator core (C++) and navforge_sim, its MatterSim-compatible Python module.
add_library(navforge_sim_core src/simulator.cpp)
target_include_directories(navforge_sim_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_sim_core PUBLIC navforge_views navforge_features navforge_sampler)
navforge_library(navforge_sim_core)

# The Python module links these static libraries into a shared object.
set_target_properties(navforge_sim_core navforge_views navforge_features navforge_sampler navforge_formats
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(navforge_sim NO_EXTRAS python/navforge_sim.cpp)  # NO_EXTRAS: no LTO or stripping
target_link_libraries(navforge_sim PRIVATE navforge_sim_core)
# build/python/navforge_sim*.so: PYTHONPATH=build/python python3 -c 'import navforge_sim as MatterSim'
set_target_properties(navforge_sim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# `cmake --install build` puts it where Debian's python3 finds modules installed under the prefix
# (/usr/local/lib/python3.X/dist-packages by default).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print('lib/python%d.%d/dist-packages' % sys.version_info[:2])"
                OUTPUT_VARIABLE NAVFORGE_PYTHON_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(NAVFORGE_PYTHON_DIR ${NAVFORGE_PYTHON_DIR} PARENT_SCOPE)
install(TARGETS navforge_sim LIBRARY DESTINATION ${NAVFORGE_PYTHON_DIR})
