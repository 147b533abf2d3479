find_package(GTest REQUIRED)
include(GoogleTest)

# Fast DDS 2.9 itself deletes an RTPSReader member through a base of another size
# (RTPSReader::~RTPSReader): under AddressSanitizer, tests that create DDS entities run with its
# new-delete-type-mismatch check off, appended to the caller's ASAN_OPTIONS (scripts/sanitize.sh
# sets leak and abort options); every other check stays on.
set(SNGNN2D_FASTDDS_TEST_ENV "")
if(SNGNN2D_SANITIZE MATCHES "address")
  set(SNGNN2D_FASTDDS_TEST_ENV
      ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::new_delete_type_mismatch=0")
endif()

# sngnn2d_add_test(<name> [FASTDDS] [TIMEOUT s] SOURCES <files...> LIBS <targets...>
#                  [PROPERTIES <ctest properties...>])
# One executable per unit; every TEST() is registered with ctest individually, with TIMEOUT
# (default 600 s) and the extra PROPERTIES. FASTDDS: the test creates DDS entities (see
# SNGNN2D_FASTDDS_TEST_ENV).
function(sngnn2d_add_test name)
  cmake_parse_arguments(ARG "FASTDDS" "TIMEOUT" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  foreach(src ${ARG_SOURCES})  # a missing test must not pass silently
    if(NOT IS_ABSOLUTE ${src} AND NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
      message(FATAL_ERROR "test ${name}: ${src} does not exist")
    endif()
  endforeach()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main sngnn2d_build_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    SNGNN2D_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SNGNN2D_SOCNAV1_DIR="${PROJECT_SOURCE_DIR}/../shared/data/socnav1")
  set(env "")
  if(ARG_FASTDDS)
    set(env ${SNGNN2D_FASTDDS_TEST_ENV})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} ${ARG_PROPERTIES} ${env})
endfunction()

# The tests of each part that is built (SNGNN2D_BUILD_<PART>); a part that is off takes its tests
# with it.
add_subdirectory(engine)
add_subdirectory(idl)  # .msg and IDL agree; idl/README.md's idlc commands work as written
foreach(part ADAPTERS TRAINING SIM COMPONENT)
  if(SNGNN2D_BUILD_${part})
    string(TOLOWER ${part} dir)
    add_subdirectory(${dir})
  endif()
endforeach()
if(TARGET sngnn2d_authors_import)
  add_subdirectory(tools)  # the authors' checkpoint importer and the paper schema's conformance
endif()
if(SNGNN2D_BUILD_COMPONENT)
  add_subdirectory(soak)  # soak test of sngnn2d_node (tests/soak/README.md)
endif()

# Fuzz targets: replay ctests of the committed corpora (every build), libFuzzer binaries with
# SNGNN2D_BUILD_FUZZERS (tests/fuzz/README.md).
add_subdirectory(fuzz)

# Install this build to a temporary prefix and build the out-of-tree consumer against it (label
# install); build the .deb and inspect it (label package). Not under sanitizers or libFuzzer:
# the installed static libraries are instrumented and the consumer does not link the runtime.
if(SNGNN2D_TEST_PACKAGE AND NOT SNGNN2D_SANITIZE AND NOT SNGNN2D_BUILD_FUZZERS)
  add_subdirectory(install)
endif()

# clang-format --dry-run over the tracked C++ sources (label lint, scripts/check-format.sh).
find_program(SNGNN2D_CLANG_FORMAT clang-format)
find_program(SNGNN2D_GIT git)
if(SNGNN2D_CLANG_FORMAT AND SNGNN2D_GIT AND EXISTS ${PROJECT_SOURCE_DIR}/.git
   AND NOT SNGNN2D_SANITIZE AND NOT SNGNN2D_BUILD_FUZZERS)  # once, in the normal build
  add_test(NAME format_check COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
  set_tests_properties(format_check PROPERTIES LABELS lint TIMEOUT 300)
else()
  message(STATUS "format_check not registered (needs clang-format, git and a checkout; not in "
                 "sanitizer or fuzzer builds)")
endif()
