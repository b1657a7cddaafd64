# libFuzzer targets with AddressSanitizer and UBSan (docs/robustness.md), built only in a build
# configured with clang and -DNAVFORGE_FUZZ=ON (`make fuzz` does it in build-fuzz/): the normal
# build is unchanged. Every library is compiled with the sanitizers there (the top CMakeLists).
set(NAVFORGE_FUZZ_TARGETS shard manifest dataset connectivity r2r house tsv hdf5 tokenizers trajectories sim)
set(fuzz_libs_shard navforge_formats)
set(fuzz_libs_manifest navforge_formats)
set(fuzz_libs_dataset navforge_features navforge_corpus)
set(fuzz_libs_connectivity navforge_formats)
set(fuzz_libs_r2r navforge_formats)
set(fuzz_libs_house navforge_world)
set(fuzz_libs_tsv navforge_features)
set(fuzz_libs_hdf5 navforge_features_hdf5)
set(fuzz_libs_tokenizers navforge_corpus)
set(fuzz_libs_trajectories navforge_nav)
set(fuzz_libs_sim navforge_sim_core)
add_custom_target(fuzz)
foreach(t ${NAVFORGE_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${t} PRIVATE NAVFORGE_FUZZ_WORLD="${CMAKE_CURRENT_SOURCE_DIR}/world"
                             NAVFORGE_BERT_VOCAB="${PROJECT_SOURCE_DIR}/examples/data/bert-base-uncased-vocab.txt")
  add_dependencies(fuzz fuzz_${t})
endforeach()
# The Python module's entry points: its source compiled in, the interpreter embedded.
add_executable(fuzz_python fuzz_python.cpp ${PROJECT_SOURCE_DIR}/sim/python/navforge_sim.cpp)
target_compile_definitions(fuzz_python PRIVATE NAVFORGE_SIM_EMBEDDED NAVFORGE_FUZZ_WORLD="${CMAKE_CURRENT_SOURCE_DIR}/world")
target_link_libraries(fuzz_python PRIVATE navforge_sim_core pybind11::embed)
target_link_options(fuzz_python PRIVATE -fsanitize=fuzzer)
add_dependencies(fuzz fuzz_python)
# The HDF5 target writes its files with the HDF5 API itself.
target_include_directories(fuzz_hdf5 SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(fuzz_hdf5 PRIVATE ${HDF5_C_LIBRARIES})
