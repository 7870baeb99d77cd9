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

# The microcontroller build, checked from the host: the host float reference of the firmware's
# loop, then a script that cross-builds the firmware, runs it in qemu-system-arm (with the
# instruction-counting plugin) and compares the two final states.
add_executable(e2a_host_reference firmware/e2a_host_reference.cpp)
target_link_libraries(e2a_host_reference PRIVATE ntrailer::ntrailer ntrailer_warnings)
find_program(NTRAILER_ARM_GXX arm-none-eabi-g++)
find_program(NTRAILER_QEMU_ARM qemu-system-arm)
if(NTRAILER_ARM_GXX AND NTRAILER_QEMU_ARM)
  add_test(NAME firmware_e2a_qemu
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/firmware/run_firmware_test.py
                   --source ${PROJECT_SOURCE_DIR} --build ${CMAKE_CURRENT_BINARY_DIR}/firmware-cross
                   --host-reference $<TARGET_FILE:e2a_host_reference>)
  set_tests_properties(firmware_e2a_qemu PROPERTIES TIMEOUT 300)
else()
  message(WARNING "arm-none-eabi-g++ or qemu-system-arm missing (scripts/install-deps.sh): "
                  "the firmware test is not registered")
endif()

# No allocation in the real-time calls (operator new counted, EIGEN_RUNTIME_NO_MALLOC).
ntrailer_add_gtest(test_no_allocation unit/test_no_allocation.cpp)
