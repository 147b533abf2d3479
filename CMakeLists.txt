cmake_minimum_required(VERSION 3.25)
project(sngnn2d VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Human-aware navigation maps from graph neural networks (SNGNN-2D) as a DDS component")

# ---- Options (all prefixed SNGNN2D_) ---------------------------------------------------------
option(SNGNN2D_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(SNGNN2D_NATIVE "Compile with -march=native (benchmarks only; binaries will not be portable)" OFF)
option(SNGNN2D_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SNGNN2D_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SNGNN2D_BUILD_ADAPTERS "Build the planner-grid adapters (needs OpenCV)" ON)
option(SNGNN2D_BUILD_TRAINING "Build the training library (scenario generator, trainers)" ON)
# A part whose prerequisites are off is off too (and hidden from the cache editors).
include(CMakeDependentOption)
cmake_dependent_option(SNGNN2D_BUILD_SIM "Build the navigation simulator and GMM baseline (needs adapters)"
                       ON "SNGNN2D_BUILD_ADAPTERS" OFF)
cmake_dependent_option(SNGNN2D_BUILD_TOOLS "Build the sngnn2d command-line tool (needs adapters and training)"
                       ON "SNGNN2D_BUILD_ADAPTERS;SNGNN2D_BUILD_TRAINING" OFF)
cmake_dependent_option(SNGNN2D_BUILD_COMPONENT "Build the Fast DDS component and IDL types (needs adapters)"
                       ON "SNGNN2D_BUILD_ADAPTERS" OFF)
cmake_dependent_option(SNGNN2D_BUILD_EXAMPLES "Build the component's example programs (needs the component)"
                       ON "SNGNN2D_BUILD_COMPONENT" OFF)
option(SNGNN2D_TEST_PACKAGE "Register the ctests that install this build to a temporary prefix and build a .deb (labels install, package)" ON)
set(SNGNN2D_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread (empty: none)")
option(SNGNN2D_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (clang only; instruments everything)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Sngnn2dHelpers)  # sngnn2d_add_library(), the install folders (GNUInstallDirs)

# Project-wide warning and ISA flags live on an interface target so that only our own targets
# get them (not generated IDL code, not third-party headers).
add_library(sngnn2d_build_flags INTERFACE)
target_compile_options(sngnn2d_build_flags INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${SNGNN2D_WERROR}>:-Werror>
                       $<$<BOOL:${SNGNN2D_NATIVE}>:-march=native>)
if(SNGNN2D_SANITIZE)
  # Line tables (-g1) are all a sanitizer report needs for file:line stack traces, at half the
  # compile time of full debug information (scripts/sanitize.sh).
  target_compile_options(sngnn2d_build_flags INTERFACE -fsanitize=${SNGNN2D_SANITIZE} -fno-omit-frame-pointer -g1)
  target_link_options(sngnn2d_build_flags INTERFACE -fsanitize=${SNGNN2D_SANITIZE})
  if(SNGNN2D_SANITIZE MATCHES "undefined")
    # Undefined behaviour aborts the test that hit it (by default UBSan prints and goes on).
    target_compile_options(sngnn2d_build_flags INTERFACE -fno-sanitize-recover=undefined)
  endif()
endif()
# libFuzzer build (scripts/fuzz.sh): every target, generated IDL code included, gets coverage
# instrumentation, AddressSanitizer and UBSan (UB aborts); tests/fuzz links -fsanitize=fuzzer.
if(SNGNN2D_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR SNGNN2D_SANITIZE)
    message(FATAL_ERROR "SNGNN2D_BUILD_FUZZERS needs clang++ (CXX=clang++, found "
                        "${CMAKE_CXX_COMPILER_ID}) and brings its own sanitizers (SNGNN2D_SANITIZE "
                        "= '${SNGNN2D_SANITIZE}' must be empty)")
  endif()
  # The ignorelists spare the dense numeric kernels coverage counters and UBSan (not ASan).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt
    -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/ubsan_ignorelist.txt
    -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(engine)
# The parts in the order of their dependencies (options above; each folder must exist).
set(SNGNN2D_PARTS "")
foreach(part ADAPTERS TRAINING COMPONENT SIM TOOLS EXAMPLES)
  if(SNGNN2D_BUILD_${part})
    string(TOLOWER ${part} dir)
    list(APPEND SNGNN2D_PARTS ${dir})
  endif()
endforeach()
foreach(dir ${SNGNN2D_PARTS})
  add_subdirectory(${dir})
endforeach()

if(SNGNN2D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SNGNN2D_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# cmake --install: the package config files, the shipped models; cpack -G DEB (docs/packaging.md).
include(Sngnn2dPackaging)
