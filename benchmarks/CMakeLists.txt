# Benchmarks are built and run only by `make bench` (the `benchmarks` target): they take minutes,
# and `make test` need not compile them.
add_custom_target(benchmarks)
# navforge_benchmark(NAME SOURCE LIBRARY [TORCH]): one benchmark executable, outside `all`, in the
# `benchmarks` target; TORCH reuses the precompiled libtorch header.
function(navforge_benchmark name source library)
  add_executable(${name} EXCLUDE_FROM_ALL ${source})
  add_dependencies(benchmarks ${name})
  target_link_libraries(${name} PRIVATE ${library} navforge_common)
  if("TORCH" IN_LIST ARGN)
    navforge_use_torch_pch(${name})
  endif()
endfunction()
navforge_benchmark(bench-feature-store bench_feature_store.cpp navforge_features)
navforge_benchmark(bench-featurize bench_featurize.cpp navforge_featurize)
navforge_benchmark(bench-speaker bench_speaker.cpp navforge_speaker TORCH)
navforge_benchmark(bench-pretrain-model bench_pretrain_model.cpp navforge_pretrain TORCH)
navforge_benchmark(bench-mesh bench_mesh.cpp navforge_world)
navforge_benchmark(bench-sim bench_sim.cpp navforge_sim_core)
navforge_benchmark(bench-nav-env bench_nav_env.cpp navforge_nav)
navforge_benchmark(bench-follower bench_follower.cpp navforge_follower TORCH)
