# The executables' plumbing (tool_main, --version, exit codes, malloc settings) and option sets
# (--agent, --resume; dist/ adds --shard for the stages that scale out). Only executables link it: no
# library parses a command line.
add_library(navforge_common src/tool.cpp src/resume_option.cpp)
target_include_directories(navforge_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# sampler: agent_option.h names the agent models of navforge/sampler/geometry.h.
target_link_libraries(navforge_common PUBLIC navforge_formats navforge_sampler CLI11::CLI11)
navforge_library(navforge_common)
