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

# Testbed: sensors, estimator, actuators, model errors, seeds, sweeps and the paper's findings.
ntrailer_add_gtest(test_testbed_models testbed/test_testbed_models.cpp)
ntrailer_add_gtest(test_testbed_runs testbed/test_testbed_runs.cpp)
ntrailer_add_gtest(test_sweep testbed/test_sweep.cpp)
add_test(NAME sweep_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/testbed/sweep_cli_test.sh
         $<TARGET_FILE:ntrailer_cli>)
ntrailer_add_gtest(test_findings testbed/test_findings.cpp)
