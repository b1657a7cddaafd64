find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)

add_library(navforge_mesh
  src/mesh.cpp
  src/raycast.cpp
  src/render.cpp
  src/navgraph.cpp
)
target_include_directories(navforge_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_mesh PUBLIC navforge_views PRIVATE assimp::assimp embree)

add_executable(mesh-graph tools/mesh_graph.cpp)
target_link_libraries(mesh-graph PRIVATE navforge_mesh navforge_common)

add_executable(render-skyboxes tools/render_skyboxes.cpp)
target_link_libraries(render-skyboxes PRIVATE navforge_mesh navforge_common)
