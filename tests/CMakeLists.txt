find_package(GTest QUIET)
affctx_require(GTest_FOUND "GoogleTest" "libgtest-dev googletest")
include(GoogleTest)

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
  gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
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
set_tests_properties(distributed.two_ranks PROPERTIES TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
# The cluster launch of docs/design/training.md (a hostfile, --bind-to none) with this machine as the one node.
add_test(NAME distributed.hostfile
         COMMAND ${MPIEXEC_EXECUTABLE} --hostfile ${CMAKE_CURRENT_SOURCE_DIR}/distributed/localhost.hosts
                 ${MPIEXEC_NUMPROC_FLAG} 2 --bind-to none $<TARGET_FILE:test_distributed>
                 --gtest_filter=DataParallel.TwoRanksOfOneImageEqualOneProcessOfTwoImages:GradientAverager.*)
set_tests_properties(distributed.hostfile PROPERTIES TIMEOUT 600 PROCESSORS 2
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")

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
