# Fuzz targets (README.md). Target <t> is fuzz_<t>.cpp (LLVMFuzzerTestOneInput and the seed
# generator makeSeeds) with its committed corpus in corpus/fuzz_<t>/:
#  - every build: fuzz_<t>_replay (with replay_main.cpp) and ctest fuzz_replay_<t>, which runs every
#    file of the corpus through the target (under SNGNN2D_SANITIZE too);
#  - SNGNN2D_BUILD_FUZZERS=ON (clang; the top-level CMakeLists.txt instruments every library): the
#    libFuzzer binary fuzz_<t>, and ctest fuzz_replay_<t> runs it once over the corpus (-runs=0).
#    scripts/fuzz.sh builds and runs these.

# sngnn2d_fuzz_target(<t> LIBS <targets...>)
function(sngnn2d_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_${name})
  if(NOT EXISTS ${src} OR NOT IS_DIRECTORY ${corpus})
    message(FATAL_ERROR "fuzz target ${name}: ${src} or its corpus ${corpus} does not exist")
  endif()
  if(SNGNN2D_BUILD_FUZZERS)
    set(exe fuzz_${name})
    add_executable(${exe} ${src})
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    set(command ${exe} -runs=0 ${corpus})
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} ${src} replay_main.cpp)
    set(command ${exe} ${corpus})
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_LIBS} sngnn2d_build_flags)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME fuzz_replay_${name} COMMAND ${command})
  # UBSan (when built with it) fails the test instead of printing and going on.
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 600
                       ENVIRONMENT "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endfunction()

sngnn2d_fuzz_target(socnav1 LIBS sngnn2d::engine)
sngnn2d_fuzz_target(inference LIBS sngnn2d::engine)
sngnn2d_fuzz_target(model LIBS sngnn2d::engine nlohmann_json::nlohmann_json)
if(TARGET sngnn2d_authors_import)  # built with the tools
  sngnn2d_fuzz_target(authors LIBS sngnn2d_authors_import)
endif()
if(TARGET sngnn2d_component)
  sngnn2d_fuzz_target(cdr_scene LIBS sngnn2d::component)
endif()
