configure_file(include/navforge/formats/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/navforge/formats/version.h @ONLY)

add_library(navforge_formats
  src/error.cpp
  src/atomic_file.cpp
  src/sha256.cpp
  src/json_io.cpp
  src/shard.cpp
  src/manifest.cpp
  src/dataset.cpp
  src/r2r.cpp
  src/connectivity.cpp
  src/r2r_tokenizer.cpp
  src/unicode.cpp
  src/wordpiece.cpp
  src/parallel.cpp
  src/base64.cpp
  src/half.cpp
  src/partial_dataset.cpp
  src/sharded_output.cpp
)
target_include_directories(navforge_formats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
target_link_libraries(navforge_formats PUBLIC nlohmann_json::nlohmann_json Threads::Threads
                                        PRIVATE simdjson::simdjson)
navforge_library(navforge_formats)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/navforge/formats/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/navforge/formats)

