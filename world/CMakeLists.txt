add_library(navforge_world
  src/house.cpp          # synthetic houses: rooms, doorways, furniture, meshes
  src/instructions.cpp   # their template instructions
  src/grid.cpp           # grid worlds: the tests' fixture with closed-form geodesics
)
target_include_directories(navforge_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navforge_world PUBLIC navforge_mesh navforge_sampler)

add_executable(make-houses tools/make_houses.cpp)
target_link_libraries(make-houses PRIVATE navforge_world navforge_common)

add_executable(make-house-instructions tools/make_house_instructions.cpp)
target_link_libraries(make-house-instructions PRIVATE navforge_world navforge_common)

foreach(tool make-grid-world make-grid-instructions)
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} tools/${source}.cpp)
  target_link_libraries(${tool} PRIVATE navforge_world navforge_common)
endforeach()
