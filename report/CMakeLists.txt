add_library(navforge_report src/report.cpp)
target_include_directories(navforge_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(navforge_report SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The report's charts are drawn and written as PNG with OpenCV (no DNN).
target_link_libraries(navforge_report PUBLIC navforge_pipeline opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)

add_executable(navforge tools/navforge.cpp)
target_link_libraries(navforge PRIVATE navforge_report navforge_common)
