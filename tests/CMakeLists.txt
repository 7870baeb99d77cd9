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
ntrailer_add_gtest(test_unit
  unit/test_angles.cpp
  unit/test_controller.cpp
  unit/test_kinematics.cpp
  unit/test_reference.cpp
  unit/test_scaling.cpp
  unit/test_vfo.cpp)
ntrailer_add_gtest(test_property property/test_properties.cpp)
ntrailer_add_gtest(test_paper_scenarios regression/test_paper_scenarios.cpp)
ntrailer_add_gtest(test_scenario_errors scenario/test_scenario_errors.cpp)
if(TARGET ntrailer_cli)
  ntrailer_add_gtest(test_cli cli/test_cli.cpp)
  target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
  add_dependencies(test_cli ntrailer_cli)
endif()

# A project outside this tree uses the installed package through find_package(ntrailer).
add_test(NAME consumer.find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
                 -DGENERATOR=${CMAKE_GENERATOR}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer.find_package PROPERTIES LABELS "install" TIMEOUT 300)
ntrailer_add_gtest(test_joint_guard guard/test_joint_guard.cpp)
