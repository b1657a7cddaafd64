# The executables' plumbing (tool_main, --version, exit codes, malloc settings) and option sets
# (--agent, --resume, --threads/--device/--connectivity, the options a provenance records; dist/
# adds --shard for the stages that scale out), and shard-info. Only executables link it: no
# library parses a command line.
add_library(navforge_common src/tool.cpp src/resume_option.cpp src/provenance_options.cpp)
target_include_directories(navforge_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_common PUBLIC navforge_formats CLI11::CLI11)
navforge_library(navforge_common)

# shard-info reads any navforge shard; it lives here, above formats/, so that no library folder's
# tool reaches up the stack for the command-line helpers.
navforge_tool(shard-info tools/shard_info.cpp navforge_formats navforge_common)
