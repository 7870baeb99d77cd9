find_package(GTest REQUIRED)
include(GoogleTest)

# ntrailer_add_gtest(NAME SOURCES...): a GoogleTest binary whose tests ctest lists one by one.
function(ntrailer_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ntrailer::ntrailer GTest::gtest_main GTest::gmock
                        ntrailer_warnings)
  target_compile_definitions(${name} PRIVATE
    NTRAILER_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regression/data"
    NTRAILER_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

ntrailer_add_gtest(test_regression regression/test_reference_runs.cpp)

# Guarantees: the step cannot be broken (unit hazards and a seeded random campaign).
ntrailer_add_gtest(test_step_safety property/test_step_safety.cpp)

# Guarantees: broken scenario files through the CLI binary, with their exact messages.
ntrailer_add_gtest(test_bad_scenarios cli/test_bad_scenarios.cpp)
target_compile_definitions(test_bad_scenarios PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_bad_scenarios ntrailer_cli)
ntrailer_add_gtest(test_outputs cli/test_outputs.cpp)
target_compile_definitions(test_outputs PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_outputs ntrailer_cli)

# Guarantees: a 24-hour simulated E4 through the library (a few seconds optimised; the
# release-only label keeps it out of the sanitizer run).
add_executable(test_long_run property/test_long_run.cpp)
target_link_libraries(test_long_run PRIVATE ntrailer::ntrailer GTest::gtest_main ntrailer_warnings)
gtest_discover_tests(test_long_run DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "release-only;long"
                     TIMEOUT 300)

# Guarantees: the fuzzers, each for a bounded time over its committed seed corpus; a crash, a
# sanitizer report or a broken invariant fails the test and leaves its reproducer in
# build/<preset>/fuzz-runs/<target>/artifacts/.
if(NTRAILER_BUILD_FUZZERS)
  foreach(target scenario_loader control_step)
    string(REGEX REPLACE "_.*" "" corpus ${target})
    if(corpus STREQUAL "control")
      set(corpus step)
    endif()
    add_test(NAME fuzz_${target}
             COMMAND ${PROJECT_SOURCE_DIR}/fuzz/run-fuzzer.sh ${PROJECT_BINARY_DIR}/fuzz/fuzz_${target}
                     ${PROJECT_SOURCE_DIR}/fuzz/corpus/${corpus}
                     ${PROJECT_BINARY_DIR}/fuzz-runs/${target} ${NTRAILER_FUZZ_SECONDS})
    set_tests_properties(fuzz_${target} PROPERTIES LABELS "fuzz;release-only"
                         TIMEOUT 300)
  endforeach()
endif()

# Guarantees: valgrind's memcheck on the CLI over a paper scenario, and over a rejected file.
find_program(NTRAILER_VALGRIND valgrind)
if(NTRAILER_VALGRIND AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(memcheck ${NTRAILER_VALGRIND} --error-exitcode=99 --leak-check=full
      --errors-for-leak-kinds=definite,indirect --show-leak-kinds=definite,indirect -q)
  add_test(NAME valgrind_cli_simulate_e1a
           COMMAND ${memcheck} $<TARGET_FILE:ntrailer_cli> simulate e1a
                   -o ${CMAKE_CURRENT_BINARY_DIR}/valgrind-e1a --force -q)
  add_test(NAME valgrind_cli_rejected_scenario
           COMMAND sh -c "\"$0\" \"$@\"; test $? -eq 2" ${memcheck} $<TARGET_FILE:ntrailer_cli>
                   validate ${PROJECT_SOURCE_DIR}/fuzz/corpus/scenario/bad-eta-equals-k_p.yaml)
  set_tests_properties(valgrind_cli_simulate_e1a valgrind_cli_rejected_scenario PROPERTIES
                       LABELS "release-only;memcheck" TIMEOUT 300)
endif()
