cmake_minimum_required(VERSION 3.18)
project(ntrailer VERSION 0.1.0 DESCRIPTION "Cascaded VFO control of non-standard N-trailer robots"
        LANGUAGES CXX)

string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" NTRAILER_TOP_LEVEL)
option(NTRAILER_BUILD_APPS "Build the ntrailer command-line tool" ON)
option(NTRAILER_BUILD_TESTS "Build the test suite" ${NTRAILER_TOP_LEVEL})
option(NTRAILER_BUILD_BENCHMARKS "Build the Google Benchmark suites" ${NTRAILER_TOP_LEVEL})
option(NTRAILER_BUILD_EXAMPLES "Build the examples" ${NTRAILER_TOP_LEVEL})
option(NTRAILER_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(TARGET yaml-cpp::yaml-cpp)
  set(NTRAILER_YAML_TARGET yaml-cpp::yaml-cpp)
else()
  set(NTRAILER_YAML_TARGET yaml-cpp)
endif()

add_library(ntrailer_warnings INTERFACE)
target_compile_options(ntrailer_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${NTRAILER_WARNINGS_AS_ERRORS}>:-Werror>)

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/ntrailer/version.hpp @ONLY)

# The real-time core: header-only templates (vehicle, kinematics, VFO, cascade, scaling,
# references, simulation); needs nothing but Eigen.
add_library(ntrailer_core INTERFACE)
add_library(ntrailer::core ALIAS ntrailer_core)
target_include_directories(ntrailer_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ntrailer_core INTERFACE Eigen3::Eigen)
target_compile_features(ntrailer_core INTERFACE cxx_std_17)
set_target_properties(ntrailer_core PROPERTIES EXPORT_NAME core)

# Built-in scenarios: scenarios/*.yaml compiled in.
set(NTRAILER_SCENARIOS e1a e1b e1c e2a e2b e2c e3 e4)
set(scenario_files "")
foreach(s IN LISTS NTRAILER_SCENARIOS)
  list(APPEND scenario_files ${PROJECT_SOURCE_DIR}/scenarios/${s}.yaml)
endforeach()
set(builtin_cpp ${PROJECT_BINARY_DIR}/generated/builtin_scenarios.cpp)
add_custom_command(
  OUTPUT ${builtin_cpp}
  COMMAND ${CMAKE_COMMAND} "-DSCENARIO_FILES=${scenario_files}" -DOUTPUT=${builtin_cpp}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${scenario_files} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  COMMENT "Embedding built-in scenarios" VERBATIM)

# The library: scenario files, runs, outputs, on top of the core.
add_library(ntrailer
  src/instantiations.cpp
  src/output.cpp
  src/path_follower.cpp
  src/run.cpp
  src/run_path.cpp
  src/scenario.cpp
  ${builtin_cpp})
add_library(ntrailer::ntrailer ALIAS ntrailer)
target_link_libraries(ntrailer PUBLIC ntrailer_core PRIVATE ${NTRAILER_YAML_TARGET}
                      nlohmann_json::nlohmann_json $<BUILD_INTERFACE:ntrailer_warnings>)
set_target_properties(ntrailer PROPERTIES POSITION_INDEPENDENT_CODE ON
                      VERSION ${PROJECT_VERSION} EXPORT_NAME ntrailer)

if(NTRAILER_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps/ntrailer)
endif()

if(NTRAILER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(NTRAILER_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()

if(NTRAILER_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Installation: headers, library, CMake package (find_package(ntrailer)).
install(DIRECTORY include/ntrailer DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/ntrailer/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ntrailer)
install(TARGETS ntrailer ntrailer_core EXPORT ntrailerTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT ntrailerTargets NAMESPACE ntrailer::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ntrailer)
configure_package_config_file(cmake/ntrailerConfig.cmake.in
  ${PROJECT_BINARY_DIR}/ntrailerConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ntrailer)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ntrailerConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ntrailerConfig.cmake
        ${PROJECT_BINARY_DIR}/ntrailerConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ntrailer)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ntrailer/scenarios
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.csv")
