# Benchmarks are built with everything but run only by `make bench`: they take minutes.
add_executable(bench-feature-store bench_feature_store.cpp)
target_link_libraries(bench-feature-store PRIVATE navforge_featurize)
add_executable(bench-featurize bench_featurize.cpp)
target_link_libraries(bench-featurize PRIVATE navforge_featurize)
add_executable(bench-speaker bench_speaker.cpp)
target_link_libraries(bench-speaker PRIVATE navforge_speaker)
add_executable(bench-pretrain-model bench_pretrain_model.cpp)
target_link_libraries(bench-pretrain-model PRIVATE navforge_pretrain)
