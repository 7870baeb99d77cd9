# libFuzzer targets for the scenario loader, the control step and validate <=> simulate. A
# project of its own, built with clang (-fsanitize=fuzzer,address,undefined) by the top-level
# build as an external project when clang++ is available (NTRAILER_BUILD_FUZZERS); ctest runs
# each for a bounded time over the seed corpus in fuzz/corpus/.
cmake_minimum_required(VERSION 3.18)
project(ntrailer_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
get_filename_component(root ${PROJECT_SOURCE_DIR} DIRECTORY)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# The run loop builds the comparators (controller.type); the NMPC solves with Ipopt.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Threads REQUIRED)
if(TARGET yaml-cpp::yaml-cpp)
  set(yaml_target yaml-cpp::yaml-cpp)
else()
  set(yaml_target yaml-cpp)
endif()

set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

# The built-in scenarios, embedded exactly as in the library.
file(GLOB scenario_files ${root}/scenarios/*.yaml)
set(builtin_cpp ${PROJECT_BINARY_DIR}/generated/builtin_scenarios.cpp)
add_custom_command(
  OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} "-DSCENARIO_FILES=${scenario_files}" -DOUTPUT=${builtin_cpp}
          -P ${root}/cmake/embed_scenarios.cmake
  DEPENDS ${scenario_files} ${root}/cmake/embed_scenarios.cmake VERBATIM)

add_library(ntrailer_fuzz_scenario STATIC ${root}/src/io/input.cpp ${root}/src/io/scenario.cpp ${root}/src/io/scenario_schema.cpp ${root}/src/io/scenario_warnings.cpp ${root}/src/io/yaml_reader.cpp ${root}/src/io/csv_input.cpp ${root}/src/io/recorder.cpp ${root}/src/io/scenario_write.cpp ${root}/src/path/path_follower.cpp
            ${root}/src/io/run.cpp ${root}/src/io/run_controllers.cpp
            ${root}/src/compare/lqr.cpp ${root}/src/compare/nmpc.cpp
            ${root}/src/compare/nmpc_problem.cpp ${root}/src/compare/pure_pursuit.cpp
            ${root}/src/core/instantiations.cpp ${root}/src/testbed/testbed_instantiations.cpp
            ${root}/src/plan/map.cpp ${root}/src/plan/map_file.cpp ${root}/src/plan/planner.cpp
            ${root}/src/plan/plan_output.cpp ${root}/src/io/metrics.cpp
            ${root}/src/plant/mujoco_model.cpp ${root}/src/plant/mujoco_absent.cpp
            ${builtin_cpp})
# reference.plan: the planner's Reeds-Shepp distance (OMPL, libompl itself only).
find_package(ompl REQUIRED)
find_library(NTRAILER_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH REQUIRED)
set_source_files_properties(${root}/src/plan/planner.cpp PROPERTIES COMPILE_OPTIONS
                            "-isystem;${OMPL_INCLUDE_DIR}")
target_include_directories(ntrailer_fuzz_scenario PUBLIC ${root}/include)
target_link_libraries(ntrailer_fuzz_scenario PUBLIC Eigen3::Eigen PkgConfig::IPOPT Threads::Threads
                      ${NTRAILER_OMPL_LIBRARY}
                      PRIVATE ${yaml_target} nlohmann_json::nlohmann_json)
target_compile_options(ntrailer_fuzz_scenario PUBLIC ${sanitize} -fsanitize=fuzzer-no-link)
target_link_options(ntrailer_fuzz_scenario PUBLIC ${sanitize})

foreach(target fuzz_scenario_loader fuzz_control_step fuzz_validate_simulate)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ntrailer_fuzz_scenario)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer -Wall -Wextra -Wpedantic)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
