find_package(benchmark REQUIRED)
# One benchmark program per library, bench_<part>.cpp, built when that part is (SNGNN2D_BUILD_<PART>).
set(benchmarks engine)
foreach(part ADAPTERS TRAINING COMPONENT)
  if(SNGNN2D_BUILD_${part})
    string(TOLOWER ${part} b)
    list(APPEND benchmarks ${b})
  endif()
endforeach()
foreach(b IN LISTS benchmarks)
  add_executable(bench_${b} bench_${b}.cpp)
  target_link_libraries(bench_${b} PRIVATE sngnn2d::${b} benchmark::benchmark sngnn2d_build_flags)
endforeach()
if(TARGET bench_component)
  # Benchmark-only QoS variants (SNGNN2D_BENCH_QOS), never installed.
  target_compile_definitions(bench_component PRIVATE
    SNGNN2D_BENCH_QOS_XML="${CMAKE_CURRENT_SOURCE_DIR}/bench_qos.xml")
  # Load of one node (issue 16 item 4): many robots or ROS 2 namespaces, a rate sweep.
  add_executable(bench_load bench_load.cpp)
  target_link_libraries(bench_load PRIVATE sngnn2d::component sngnn2d_build_flags)
  # sngnn2d_node as a child process: the soak test's NodeProcess (header only).
  target_include_directories(bench_load PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_load PRIVATE SNGNN2D_NODE_EXE="$<TARGET_FILE:sngnn2d_node>")
  add_dependencies(bench_load sngnn2d_node)
endif()

# Each benchmark runs once in a short smoke mode in the test suite, so that none can rot unnoticed
# (issue 16). The figures of these runs mean nothing (0.01 s per case); docs/performance.md has the
# real ones and how they were measured.
if(SNGNN2D_BUILD_TESTS)
  foreach(b IN LISTS benchmarks)
    add_test(NAME bench_${b}_smoke COMMAND bench_${b} --benchmark_min_time=0.01)
    set_tests_properties(bench_${b}_smoke PROPERTIES LABELS "bench_smoke" TIMEOUT 120)
  endforeach()
  if(TARGET bench_component)
    # A node process per case on domains 61..66; 0.2 s measured per case. The fixture cleans
    # shared-memory files around the DDS tests (tests/component/CMakeLists.txt).
    set_tests_properties(bench_component_smoke PROPERTIES
      ENVIRONMENT "SNGNN2D_BENCH_SECONDS=0.2"
      LABELS "bench_smoke;dds"
      FIXTURES_REQUIRED sngnn2d_dds)
    # bench_load --smoke: 4 robots, then 2 ROS 2 namespaces, 0.3 s each, a node process per case
    # on domain 129 (the benchmark's domains are 120..129).
    add_test(NAME bench_load_smoke COMMAND bench_load --smoke --domain 129)
    set_tests_properties(bench_load_smoke PROPERTIES
      LABELS "bench_smoke;dds"
      TIMEOUT 120
      FIXTURES_REQUIRED sngnn2d_dds)
  endif()
endif()

# bench/torch_compare.py (this engine against PyTorch, docs/performance.md) in its smoke mode, only
# where Debian's python3-torch is installed (scripts/install-deps.sh --bench): it is not a default
# dependency.
if(SNGNN2D_BUILD_TESTS AND SNGNN2D_BUILD_TOOLS)
  execute_process(COMMAND /usr/bin/python3 -c "import torch" RESULT_VARIABLE sngnn2d_torch_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(sngnn2d_torch_rc EQUAL 0)
    add_test(NAME bench_torch_compare_smoke
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/torch_compare.py --smoke
                     --build ${CMAKE_BINARY_DIR})
    # needs bench_engine and the sngnn2d tool of this build
    set_tests_properties(bench_torch_compare_smoke PROPERTIES LABELS "bench_smoke" TIMEOUT 120)
  endif()
endif()
