find_package(GTest QUIET)
affctx_require(GTest_FOUND "GoogleTest" "libgtest-dev googletest")
include(GoogleTest)

# The most seconds one test may take: the training tests take a minute or two in a Release build; the sanitizer
# builds (scripts/sanitize.sh) run them several times slower and raise this.
set(AFFCTX_TEST_TIMEOUT 900 CACHE STRING "Seconds one test may take before ctest stops it")

# One test program per library folder: tests/<folder>/*.cpp -> test_<folder>.
function(affctx_test folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${folder} PRIVATE AFFCTX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             AFFCTX_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${AFFCTX_TEST_TIMEOUT})
  affctx_use_pch(test_${folder} ${folder})
endfunction()

affctx_test(core affctx_core)
affctx_test(pddl affctx_pddl)
affctx_test(autograd affctx_autograd)
affctx_test(layers affctx_layers)
affctx_test(sim affctx_sim)
# Tests that need frames make them with synth/ (tests/train/tiny_run.h: a tiny synthetic dataset).
affctx_test(datasets affctx_datasets affctx_synth)
affctx_test(synth affctx_synth)
affctx_test(model affctx_model affctx_train affctx_synth)
affctx_test(train affctx_train affctx_eval affctx_synth)
affctx_test(eval affctx_eval affctx_train affctx_synth)
affctx_test(robot affctx_robot affctx_sim)
affctx_test(planning affctx_planning)
affctx_test(trials affctx_trials affctx_synth)
# The command-line tests run the built `affctx`.
affctx_test(apps affctx_model affctx_train affctx_eval affctx_synth)
foreach(folder model eval robot trials apps)
  if(TARGET test_${folder})
    add_dependencies(test_${folder} affctx)
  endif()
endforeach()

# The layout's rules on the source tree: dependencies point down, link lines are what the files include.
add_test(NAME layout.folders COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.sh ${CMAKE_SOURCE_DIR})

# Data-parallel training: one program run as a whole under mpirun on two ranks (its own main starts MPI).
add_executable(test_distributed ${CMAKE_CURRENT_SOURCE_DIR}/distributed/test_distributed.cpp)
target_link_libraries(test_distributed PRIVATE affctx_train affctx_synth GTest::gtest)
target_compile_definitions(test_distributed PRIVATE AFFCTX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
affctx_use_pch(test_distributed distributed)
add_test(NAME distributed.two_ranks
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe $<TARGET_FILE:test_distributed>)
# Open MPI refuses root without these (CI runs as root); --oversubscribe: a loaded or one-core machine still runs it.
set_tests_properties(distributed.two_ranks PROPERTIES TIMEOUT ${AFFCTX_TEST_TIMEOUT} PROCESSORS 2
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
# The cluster launch of docs/design/training.md (a hostfile, --bind-to none) with this machine as the one node.
add_test(NAME distributed.hostfile
         COMMAND ${MPIEXEC_EXECUTABLE} --hostfile ${CMAKE_CURRENT_SOURCE_DIR}/distributed/localhost.hosts
                 ${MPIEXEC_NUMPROC_FLAG} 2 --bind-to none $<TARGET_FILE:test_distributed>
                 --gtest_filter=DataParallel.TwoRanksOfOneImageEqualOneProcessOfTwoImages:GradientAverager.*)
set_tests_properties(distributed.hostfile PROPERTIES TIMEOUT ${AFFCTX_TEST_TIMEOUT} PROCESSORS 2
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")

# The fuzz targets (tests/fuzz, docs/design/hardening.md). In every build, test_fuzz replays each target's committed
# corpus and past findings as a test (fuzz.<target>); with AFFCTX_FUZZ (clang) each target is also a libFuzzer
# program fuzz_<target> for scripts/fuzz.sh. make_fuzz_corpus writes the binary seed files (not built by default).
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
set(fuzz_libs affctx_trials affctx_planning affctx_eval affctx_train affctx_robot affctx_model affctx_sim
    affctx_datasets affctx_pddl affctx_core)
add_executable(test_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp ${fuzz_sources})
target_compile_definitions(test_fuzz PRIVATE AFFCTX_FUZZ_REPLAY)
target_link_libraries(test_fuzz PRIVATE ${fuzz_libs})
affctx_use_pch(test_fuzz fuzz)
add_executable(make_fuzz_corpus EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/make_corpus.cpp)
target_link_libraries(make_fuzz_corpus PRIVATE ${fuzz_libs})
foreach(src ${fuzz_sources})
  get_filename_component(program ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" target ${program})
  set(inputs)
  foreach(kind corpus regressions)
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${kind}/${target})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${kind}/${target})
    endif()
  endforeach()
  add_test(NAME fuzz.${target} COMMAND test_fuzz ${target} ${inputs})
  if(AFFCTX_FUZZ)
    add_executable(${program} ${src})
    target_link_libraries(${program} PRIVATE ${fuzz_libs})
    target_link_options(${program} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

if(AFFCTX_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  affctx_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE affctx_trials affctx_eval affctx_train affctx_synth benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE AFFCTX_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    affctx_use_pch(${name} bench)
  endforeach()
endif()
