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
