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
  endif()
endif()
