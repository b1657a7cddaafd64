add_library(navforge_report src/report.cpp)
target_include_directories(navforge_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(navforge_report SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The report's charts are drawn and written as PNG with OpenCV (no DNN).
target_link_libraries(navforge_report PUBLIC navforge_corpus opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
navforge_library(navforge_report)

navforge_tool(navforge tools/navforge.cpp navforge_report navforge_common)
