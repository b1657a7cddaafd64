find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)

add_library(navforge_mesh
  src/mesh.cpp
  src/raycast.cpp
  src/render.cpp
  src/lighting.cpp
  src/navgraph.cpp
)
target_include_directories(navforge_mesh PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_mesh PUBLIC navforge_views PRIVATE assimp::assimp embree)
navforge_library(navforge_mesh)

navforge_tool(mesh-graph tools/mesh_graph.cpp navforge_mesh navforge_common)
navforge_tool(render-skyboxes tools/render_skyboxes.cpp navforge_mesh navforge_common)
