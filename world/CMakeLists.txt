add_library(navforge_world
  src/house_layout.cpp   # synthetic houses: floors, rooms, walls, doorways, stairs, lighting
  src/furniture.cpp      # their furniture catalogue and placement rules
  src/house_mesh.cpp     # their meshes and procedural textures
  src/house_json.cpp     # the house file
  src/view_labels.cpp    # what each view of a viewpoint shows (train-backbone's labels)
  src/instructions.cpp   # their template instructions
  src/grid.cpp           # grid worlds: the tests' fixture with closed-form geodesics
)
target_include_directories(navforge_world PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(navforge_world PUBLIC navforge_mesh navforge_sampler)
navforge_library(navforge_world)

foreach(tool make-houses make-house-instructions eval-house-instructions make-grid-world make-grid-instructions)
  string(REPLACE "-" "_" source ${tool})
  navforge_tool(${tool} tools/${source}.cpp navforge_world navforge_common)
endforeach()
