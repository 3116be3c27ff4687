cmake_minimum_required(VERSION 3.18)
project(affctx VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AFFCTX_NATIVE "Compile for the host's vector instructions (-march=native); OFF for portable builds" ON)
option(AFFCTX_BUILD_TESTS "Build the unit tests" ON)
option(AFFCTX_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(AFFCTX_PCH "Precompile the heavy third-party headers once (docs/benchmarks/setup_times.md)" ON)
option(AFFCTX_UNITY "Compile the heaviest folders' files a few to a unit (docs/benchmarks/setup_times.md)" ON)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(AFFCTX_NATIVE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Sanitizer and fuzzing builds (scripts/sanitize.sh, scripts/fuzz.sh; docs/design/hardening.md). AFFCTX_SANITIZE is
# a -fsanitize= list ("address,undefined" or "thread") applied to every target; undefined behaviour stops the program
# there rather than printing and going on. AFFCTX_FUZZ (clang) adds libFuzzer's coverage to every library and builds
# the fuzz targets of tests/fuzz.
set(AFFCTX_SANITIZE "" CACHE STRING "Instrument every target with -fsanitize=<list> (address,undefined | thread)")
option(AFFCTX_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(AFFCTX_SANITIZE)
  add_compile_options(-fsanitize=${AFFCTX_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${AFFCTX_SANITIZE})
  if(AFFCTX_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  if(AFFCTX_SANITIZE MATCHES "address")
    # Full allocation stacks in the processes mpirun starts, so that Open MPI's leaks can be suppressed by module.
    # GCC's ASan runtime is a shared library with a weak default of its own, so the programs must export theirs.
    add_library(affctx_asan_defaults OBJECT tests/sanitize/asan_default_options.cpp)
    link_libraries(affctx_asan_defaults)
    add_link_options(-Wl,--export-dynamic-symbol=__asan_default_options)
  endif()
endif()
if(AFFCTX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AFFCTX_FUZZ needs clang's libFuzzer: configure with CC=clang CXX=clang++ "
                        "(Debian: clang libclang-rt-14-dev), as scripts/fuzz.sh does.")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Each dependency comes from Debian; a missing one stops configuration with the package to install.
macro(affctx_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR "affctx needs ${what}: install the Debian package '${package}' "
                        "(apt-get install ${package}), or run scripts/quickstart.sh which installs everything.")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
affctx_require(Eigen3_FOUND "Eigen 3" libeigen3-dev)
find_package(OpenMP QUIET)
affctx_require(OpenMP_CXX_FOUND "OpenMP" "libgomp1 (part of g++)")
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
affctx_require(OpenCV_FOUND "OpenCV" libopencv-dev)
find_package(HDF5 QUIET COMPONENTS C CXX)
if(HDF5_FOUND AND NOT TARGET HDF5::HDF5)
  add_library(HDF5::HDF5 INTERFACE IMPORTED)
  target_include_directories(HDF5::HDF5 INTERFACE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(HDF5::HDF5 INTERFACE ${HDF5_LIBRARIES} ${HDF5_CXX_LIBRARIES})
endif()
affctx_require(HDF5_FOUND "HDF5 (C and C++)" libhdf5-dev)
find_package(PkgConfig QUIET)
affctx_require(PkgConfig_FOUND "pkg-config" pkg-config)
pkg_check_modules(MATIO QUIET IMPORTED_TARGET matio)
affctx_require(MATIO_FOUND "matio" libmatio-dev)
find_package(ZLIB QUIET)
affctx_require(ZLIB_FOUND "zlib" zlib1g-dev)
find_package(Ceres QUIET)
affctx_require(Ceres_FOUND "Ceres Solver (with SuiteSparse)" "libceres-dev libsuitesparse-dev")
find_package(yaml-cpp QUIET)
affctx_require(yaml-cpp_FOUND "yaml-cpp" libyaml-cpp-dev)
find_package(CLI11 QUIET)
affctx_require(CLI11_FOUND "CLI11" libcli11-dev)
find_package(nlohmann_json 3 QUIET)
affctx_require(nlohmann_json_FOUND "nlohmann JSON" nlohmann-json3-dev)
find_package(Protobuf QUIET)
affctx_require(Protobuf_FOUND "Protocol Buffers (to read Caffe .caffemodel weights)" "libprotobuf-dev protobuf-compiler")
find_package(MPI QUIET COMPONENTS C)
affctx_require(MPI_C_FOUND "MPI (Open MPI: data-parallel training, mpirun)" "libopenmpi-dev openmpi-bin")
find_package(Threads REQUIRED)

# Precompiled headers: most of what a file compiles is headers (about 140k lines each: the standard library, Eigen,
# and for the upper folders OpenCV and nlohmann-json), parsed once per build here instead of once per file. Two sets:
# the standard library and Eigen/Core for every folder, plus Eigen's geometry, OpenCV's core and nlohmann-json for
# the folders whose files include the whole stack (the arm, planning, the trials, the command line); loading the
# larger one costs the light folders more than it saves them (docs/benchmarks/setup_times.md). GCC takes a
# precompiled header only where the macro-defining flags agree, so the light set is made twice: without OpenMP (core,
# pddl, sim) and with it (-fopenmp defines _OPENMP and _REENTRANT). A file's own includes still name what it uses.
if(AFFCTX_PCH)
  set(affctx_pch_light <algorithm> <array> <cmath> <functional> <map> <memory> <optional> <random> <sstream>
      <string> <unordered_map> <vector> <Eigen/Core>)
  set(affctx_pch_heavy ${affctx_pch_light} <filesystem> <Eigen/Geometry> <opencv2/core.hpp> <nlohmann/json.hpp>)
  file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/pch/affctx_pch.cpp CONTENT "// The precompiled headers' own unit.\n")
  foreach(kind plain light heavy)
    add_library(affctx_pch_${kind} OBJECT ${CMAKE_BINARY_DIR}/pch/affctx_pch.cpp)
    target_link_libraries(affctx_pch_${kind} PRIVATE Eigen3::Eigen)
  endforeach()
  target_precompile_headers(affctx_pch_plain PRIVATE ${affctx_pch_light})
  target_precompile_headers(affctx_pch_light PRIVATE ${affctx_pch_light})
  target_precompile_headers(affctx_pch_heavy PRIVATE ${affctx_pch_heavy})
  target_link_libraries(affctx_pch_light PRIVATE OpenMP::OpenMP_CXX Threads::Threads)
  target_link_libraries(affctx_pch_heavy PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                        Threads::Threads)
endif()
# Gives `target` the precompiled header that suits `folder` (its source folder; a test program's: the one it tests).
function(affctx_use_pch target folder)
  if(NOT AFFCTX_PCH)
    return()
  elseif(folder MATCHES "^(core|pddl|sim)$")
    target_precompile_headers(${target} REUSE_FROM affctx_pch_plain)
  elseif(folder MATCHES "^(robot|planning|trials|apps|bench)$")
    target_precompile_headers(${target} REUSE_FROM affctx_pch_heavy)
  else()
    target_precompile_headers(${target} REUSE_FROM affctx_pch_light)
  endif()
endfunction()

# Each folder is one library with one job (docs/design/layout.md); dependencies point down only, and each link line
# is exactly what the folder's files include:
#   core, pddl <- autograd, sim <- layers, datasets <- synth, model <- train, eval, robot <- planning <- trials <- apps
function(affctx_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${folder}/*.cpp ${CMAKE_SOURCE_DIR}/${folder}/*/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARGN})
  affctx_use_pch(${name} ${folder})
endfunction()

affctx_library(affctx_core core Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)
affctx_library(affctx_pddl pddl)
affctx_library(affctx_autograd autograd affctx_core Eigen3::Eigen OpenMP::OpenMP_CXX)
affctx_library(affctx_sim sim affctx_core Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
affctx_library(affctx_layers layers affctx_autograd affctx_core Eigen3::Eigen ${OpenCV_LIBS})
affctx_library(affctx_datasets datasets affctx_autograd affctx_core ${OpenCV_LIBS} PkgConfig::MATIO HDF5::HDF5
               ZLIB::ZLIB Threads::Threads)
affctx_library(affctx_synth synth affctx_sim affctx_datasets affctx_core ${OpenCV_LIBS})
affctx_library(affctx_model model affctx_layers affctx_datasets affctx_autograd affctx_core ${OpenCV_LIBS} HDF5::HDF5
               protobuf::libprotobuf yaml-cpp)
# model/ reads .caffemodel files through classes generated from our own minimal subset of Caffe's caffe.proto;
# they land in the build tree as model/proto/caffe_weights.pb.{h,cc}.
protobuf_generate(TARGET affctx_model PROTOS ${CMAKE_SOURCE_DIR}/model/proto/caffe_weights.proto
                  IMPORT_DIRS ${CMAKE_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_BINARY_DIR})
target_include_directories(affctx_model PUBLIC ${CMAKE_BINARY_DIR})
affctx_library(affctx_train train affctx_model affctx_layers affctx_datasets affctx_autograd affctx_core
               MPI::MPI_C nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX Threads::Threads)
affctx_library(affctx_eval eval affctx_model affctx_layers affctx_datasets affctx_core ${OpenCV_LIBS}
               nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX Threads::Threads)
affctx_library(affctx_robot robot affctx_model affctx_datasets affctx_core Eigen3::Eigen Ceres::ceres ${OpenCV_LIBS}
               yaml-cpp nlohmann_json::nlohmann_json)
affctx_library(affctx_planning planning affctx_robot affctx_pddl affctx_model affctx_layers affctx_datasets affctx_core
               Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
# The shipped PDDL domain is compiled into the planning library (planning/affordance.pddl stays the file people read
# and other planners take), as the generated header planning/affordance_domain_text.h in the build tree.
set(affctx_domain_file ${CMAKE_SOURCE_DIR}/planning/affordance.pddl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${affctx_domain_file})
file(READ ${affctx_domain_file} AFFCTX_DOMAIN_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/planning/affordance_domain_text.h
     CONTENT "// Generated by CMake from planning/affordance.pddl: edit that file.\n#pragma once\nconstexpr const char* kAffordanceDomainText = R\"PDDL(@AFFCTX_DOMAIN_TEXT@)PDDL\";\n"
     @ONLY)
target_include_directories(affctx_planning PUBLIC ${CMAKE_BINARY_DIR})
affctx_library(affctx_trials trials affctx_planning affctx_robot affctx_eval affctx_synth affctx_sim affctx_model
               affctx_layers affctx_datasets affctx_core Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json)

# The paper's published numbers travel with the binary: copied next to it and installed with it.
set(AFFCTX_DATA_DIR "${CMAKE_INSTALL_PREFIX}/share/affctx")
file(COPY ${CMAKE_SOURCE_DIR}/eval/data DESTINATION ${CMAKE_BINARY_DIR}/share/affctx)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/eval/data DESTINATION share/affctx)

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp)
add_executable(affctx ${app_sources})
target_link_libraries(affctx PRIVATE affctx_trials affctx_planning affctx_robot affctx_eval affctx_train affctx_synth
                      affctx_model affctx_layers affctx_datasets affctx_sim affctx_autograd affctx_core
                      CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_compile_definitions(affctx PRIVATE AFFCTX_VERSION="${PROJECT_VERSION}"
                           AFFCTX_INSTALLED_DATA_DIR="${AFFCTX_DATA_DIR}")
affctx_use_pch(affctx apps)
# Unity batches where every file compiles the same heavy headers and templates (the command line: CLI11 and most of
# the libraries' headers; the arm, planning, the trials and the scene models: Eigen's geometry and decompositions):
# compiled four or five to a unit, they are parsed and instantiated once per unit. A change to one file recompiles
# its batch; the network's folders (autograd, layers) stay one file per unit.
if(AFFCTX_UNITY)
  set_target_properties(affctx PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
  foreach(target affctx_sim affctx_robot affctx_planning affctx_trials)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
  endforeach()
endif()
install(TARGETS affctx RUNTIME DESTINATION bin)

if(AFFCTX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
