add_library(navforge_report src/report.cpp)
target_include_directories(navforge_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_report PUBLIC navforge_pipeline)

add_executable(navforge tools/navforge.cpp)
target_link_libraries(navforge PRIVATE navforge_report navforge_common)
