find_package(GTest REQUIRED)
find_package(assimp REQUIRED)  # the glb round trip of test_world.cpp
include(GoogleTest)

add_executable(navforge_tests
  test_formats.cpp
  test_r2r_connectivity.cpp
  test_tokenizers.cpp
  test_graph.cpp
  test_geometry.cpp
  test_sampling.cpp
  test_tools.cpp
  test_features.cpp
  test_skybox.cpp
  test_backbone.cpp
  test_train_backbone.cpp
  test_featurize.cpp
  test_hdf5.cpp
  test_speaker.cpp
  test_pipeline.cpp
  test_pretrain.cpp
  test_world.cpp
  test_nav_env.cpp
  test_follower.cpp
  test_hostile_input.cpp
  test_nn.cpp
)
target_link_libraries(navforge_tests PRIVATE navforge_common navforge_featurize navforge_nn navforge_features_hdf5 navforge_speaker navforge_pipeline navforge_pretrain navforge_world navforge_nav navforge_follower assimp::assimp GTest::gtest_main)
target_compile_definitions(navforge_tests PRIVATE
  NAVFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  NAVFORGE_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(navforge_tests tools navforge_sim)
gtest_discover_tests(navforge_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The pipeline stages end to end from outside, with the Python reader package (numpy, torch,
# networkx from scripts/setup.sh) and the R2R data.
add_test(NAME python_pipeline
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_pipeline.py)
set_tests_properties(python_pipeline PROPERTIES TIMEOUT 600
  ENVIRONMENT "NAVFORGE_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# MatterSim's discretized agent on every step of R2R train: make-triplets and the PREVALENT, HAMT
# and DUET exports against an independent statement of the simulator and its writers.
add_test(NAME python_conventions
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_conventions.py)
set_tests_properties(python_conventions PROPERTIES TIMEOUT 600
  ENVIRONMENT "NAVFORGE_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# navforge_sim from Python: the MatterSim API over the 90 graphs, EnvDrop's episode loop, rendering.
add_test(NAME python_sim
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_sim.py)
set_tests_properties(python_sim PROPERTIES TIMEOUT 600
  ENVIRONMENT "NAVFORGE_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};NAVFORGE_PYTHON=${CMAKE_BINARY_DIR}/python")

# navforge_sim under Python threads: two simulators in two threads (no warm-up), one shared by two
# threads, eight rendering in eight threads against the same walks on one thread, every entry point
# in random order from two threads. Again below against the sanitized build of the module.
add_test(NAME python_sim_threads
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_sim_threads.py)
set_tests_properties(python_sim_threads PROPERTIES TIMEOUT 600
  ENVIRONMENT "NAVFORGE_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};NAVFORGE_PYTHON=${CMAKE_BINARY_DIR}/python")

# eval-nav against an independent statement of R2R's metrics, nDTW, SDTW and CLS.
add_test(NAME python_eval_nav
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_eval_nav.py)
set_tests_properties(python_eval_nav PROPERTIES TIMEOUT 600
  ENVIRONMENT "NAVFORGE_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# The library layers seen in the link lines: only featurize links OpenCV DNN, only the HDF5 format
# links libhdf5, the corpus and model stages link no OpenCV.
add_test(NAME link_dependencies
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_link_dependencies.py ${CMAKE_BINARY_DIR})
set_tests_properties(link_dependencies PROPERTIES TIMEOUT 60)

# `make demo` end to end, into a scratch folder, so a broken demo fails the tests.
add_test(NAME demo_runs
  COMMAND bash ${PROJECT_SOURCE_DIR}/examples/demo.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/demo-test-out)
# Started first (COST) and not alone: it leaves part of a core idle (1.6 of 2 cores), which the
# unit tests fill. Its time under the 10 minutes `make demo` promises is make demo's own to show.
set_tests_properties(demo_runs PROPERTIES TIMEOUT 900 FIXTURES_SETUP demo_output COST 2000)
# The demo again into the same folder, on one thread, its trained models reused (the trainers'
# own tests show theirs reproducible): every output but the logs must have the same bytes. The
# whole demo twice, trainings included, is `make demo-reproducible` (a second demo here doubled
# make test's critical path).
add_test(NAME demo_reproducible
  COMMAND bash ${PROJECT_SOURCE_DIR}/examples/demo_reproducible.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_BINARY_DIR}/demo-test-out --quick)
# Not serial: tests that do not read the demo's folder run beside it; those that do take its lock.
# COST: ctest starts it as soon as demo_runs ends, so the unit tests fill the other core meanwhile.
set_tests_properties(demo_reproducible PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED demo_output RESOURCE_LOCK demo_output_folder
                     COST 1000)

# Scale-out: every stage under mpirun -np 2 equals one process; a failed rank is named; reruns
# keep finished shards (tests/scaleout/mpi_equivalence.sh). Only where the build has MPI.
# Not serial (nor is pipeline_make): each works in a folder of its own, and run alone after the
# demo's second run they added their 116 s to make test's critical path.
if(NAVFORGE_MPI_BUILT)
  add_test(NAME mpi_equivalence
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scaleout/mpi_equivalence.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
            ${CMAKE_BINARY_DIR}/mpi-equivalence-out)
  set_tests_properties(mpi_equivalence PROPERTIES TIMEOUT 900)
endif()
# The pipeline Makefiles: make reruns only what changed; killed mid-stage and rerun, the same bytes.
add_test(NAME pipeline_make
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scaleout/pipeline_make.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          ${CMAKE_BINARY_DIR}/pipeline-make-out)
set_tests_properties(pipeline_make PROPERTIES TIMEOUT 900)
# The demo's navigation: the follower at least doubles the random walk's SR on the held-out houses.
add_test(NAME follower_demo
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scaleout/follower_demo.py ${CMAKE_BINARY_DIR}/demo-test-out)
set_tests_properties(follower_demo PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED demo_output RESOURCE_LOCK demo_output_folder)
# The demo's pre-training: both accuracies far above chance on the held-out houses; the action
# loss is what teaches actions (the MLM-only run's action accuracy stays below).
add_test(NAME pretrain_demo
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scaleout/pretrain_demo.py ${CMAKE_BINARY_DIR}/demo-test-out)
set_tests_properties(pretrain_demo PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED demo_output RESOURCE_LOCK demo_output_folder)
# make-triplets and pretrain-shards killed with SIGKILL while writing, rerun: the same bytes; a full disk.
add_test(NAME kill_resume
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scaleout/kill_resume.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          ${CMAKE_BINARY_DIR}/demo-test-out ${CMAKE_BINARY_DIR}/kill-resume-out)
set_tests_properties(kill_resume PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED demo_output RESOURCE_LOCK demo_output_folder)
# navforge report on the demo's output, in headless Chromium.
add_test(NAME report_chromium
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/scaleout/report_chromium.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          ${CMAKE_BINARY_DIR}/demo-test-out)
set_tests_properties(report_chromium PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE FIXTURES_REQUIRED demo_output
                     RESOURCE_LOCK demo_output_folder)
# The thread programs again, on the AddressSanitizer/UBSan build of navforge_sim (the fuzz build's;
# the Makefile builds it there): the interpreter is not instrumented, so the sanitizer's runtime is
# preloaded. (ThreadSanitizer cannot be preloaded into an uninstrumented interpreter.)
if(NAVFORGE_FUZZ_BUILD)
  execute_process(COMMAND clang++ -print-file-name=libclang_rt.asan-x86_64.so OUTPUT_VARIABLE navforge_asan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  add_test(NAME python_sim_threads_asan
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/python/test_sim_threads.py)
  set_tests_properties(python_sim_threads_asan PROPERTIES TIMEOUT 900
    ENVIRONMENT "NAVFORGE_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};NAVFORGE_PYTHON=${NAVFORGE_FUZZ_BUILD}/python;NAVFORGE_SIM_PRELOAD=${navforge_asan_runtime};NAVFORGE_THREAD_TIMEOUT=600")
  # A few seconds of libFuzzer per fuzz target (tests/fuzz) in the sanitized build `make test` makes
  # beside this one (the Makefile names it); a fresh working corpus each time, from the seeds.
  add_test(NAME fuzz_smoke
    COMMAND bash -c "rm -rf '${CMAKE_BINARY_DIR}/fuzz-smoke' && FUZZ_WORK='${CMAKE_BINARY_DIR}/fuzz-smoke' bash '${PROJECT_SOURCE_DIR}/tests/fuzz/run.sh' '${NAVFORGE_FUZZ_BUILD}' 5")
  set_tests_properties(fuzz_smoke PROPERTIES TIMEOUT 300)
endif()
# navforge installed the ordinary ways (cmake --install, the CMake package, pip into a fresh
# virtual environment, the .deb) and used from outside the source tree (tests/install).
add_test(NAME install_tree
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/install/test_install.py ${CMAKE_BINARY_DIR})
set_tests_properties(install_tree PROPERTIES TIMEOUT 600)
