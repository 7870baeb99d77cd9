cmake_minimum_required(VERSION 3.18)
project(ntrailer VERSION 0.2.0 DESCRIPTION "Cascaded VFO control of non-standard N-trailer robots"
        LANGUAGES CXX)

# The microcontroller build (preset cortex-m4f): the firmware over the header-only core, nothing
# that needs the host's libraries.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(firmware)
  return()
endif()

string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" NTRAILER_TOP_LEVEL)
option(NTRAILER_BUILD_APPS "Build the ntrailer command-line tool" ON)
option(NTRAILER_BUILD_TESTS "Build the test suite" ${NTRAILER_TOP_LEVEL})
option(NTRAILER_BUILD_BENCHMARKS "Build the Google Benchmark suites" ${NTRAILER_TOP_LEVEL})
option(NTRAILER_BUILD_EXAMPLES "Build the examples" ${NTRAILER_TOP_LEVEL})
option(NTRAILER_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

# Python bindings: on by default when top-level and pybind11 (pybind11-dev) is found.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
set(ntrailer_python_default OFF)
if(NTRAILER_TOP_LEVEL AND pybind11_FOUND)
  set(ntrailer_python_default ON)
endif()
option(NTRAILER_BUILD_PYTHON "Build the Python module ntrailer._ntrailer" ${ntrailer_python_default})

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
set(NTRAILER_SCENARIOS e1a e1b e1c e2a e2b e2c e3 e4 e1a-paper e1b-paper e1c-paper e2a-paper
                       e2b-paper e2c-paper e3-paper e4-paper e4-physics)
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
  src/core/instantiations.cpp
  src/compare/nmpc.cpp
  src/compare/nmpc_problem.cpp
  src/io/input.cpp
  src/io/output.cpp
  src/io/plotting.cpp
  src/compare/lqr.cpp
  src/compare/pure_pursuit.cpp
  src/path/path_follower.cpp
  src/io/recorder.cpp
  src/io/metrics.cpp
  src/io/run.cpp
  src/io/run_controllers.cpp
  src/io/csv_input.cpp
  src/io/scenario.cpp
  src/io/scenario_schema.cpp
  src/io/scenario_warnings.cpp
  src/io/yaml_reader.cpp
  src/io/scenario_new.cpp
  src/io/dir_writer.cpp
  src/io/scenario_write.cpp
  src/io/sweep.cpp
  src/io/compare.cpp
  src/testbed/testbed_instantiations.cpp
  src/plant/mujoco_model.cpp
  src/plan/map.cpp
  src/plan/map_file.cpp
  src/plan/planner.cpp
  src/plan/plan_output.cpp
  ${builtin_cpp})
add_library(ntrailer::ntrailer ALIAS ntrailer)
find_package(Threads REQUIRED)
# The NMPC comparator's solver (coinor-libipopt-dev, MUMPS), private: no public header includes
# Ipopt's, so a consumer links it but never compiles against it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# The planner's Reeds-Shepp distance (libompl-dev), private like Ipopt: no public header
# includes OMPL's.
# Only libompl itself: OMPL_LIBRARIES also names Boost's development libraries, which the
# runtime package does not need.
find_package(ompl REQUIRED)
find_library(NTRAILER_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH REQUIRED)
target_link_libraries(ntrailer PUBLIC ntrailer_core PRIVATE Threads::Threads ${NTRAILER_YAML_TARGET}
                      nlohmann_json::nlohmann_json PkgConfig::IPOPT ${NTRAILER_OMPL_LIBRARY}
                      $<BUILD_INTERFACE:ntrailer_warnings>)
# The physics plant (plant.model: mujoco): MuJoCo (libmujoco-dev), optional and private. Without
# it the library builds with src/plant/mujoco_absent.cpp, which refuses such a run in one line.
# Found by its header and library: Debian 12's mujoco::mujoco names a missing include folder
# (/usr/include/libqhull_r), which CMake refuses at generation.
find_path(NTRAILER_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(NTRAILER_MUJOCO_LIBRARY mujoco)
set(ntrailer_mujoco_found OFF)
if(NTRAILER_MUJOCO_INCLUDE_DIR AND NTRAILER_MUJOCO_LIBRARY)
  set(ntrailer_mujoco_found ON)
endif()
option(NTRAILER_WITH_MUJOCO "Build the MuJoCo physics plant (libmujoco-dev)"
       ${ntrailer_mujoco_found})
if(NTRAILER_WITH_MUJOCO)
  if(NOT ntrailer_mujoco_found)
    message(FATAL_ERROR "NTRAILER_WITH_MUJOCO needs MuJoCo: install libmujoco-dev "
                        "(scripts/install-deps.sh)")
  endif()
  target_sources(ntrailer PRIVATE src/plant/mujoco_plant.cpp)
  if(NOT NTRAILER_MUJOCO_INCLUDE_DIR STREQUAL "/usr/include")  # never -I the system folder
    set_source_files_properties(src/plant/mujoco_plant.cpp PROPERTIES
                                INCLUDE_DIRECTORIES ${NTRAILER_MUJOCO_INCLUDE_DIR})
  endif()
  target_link_libraries(ntrailer PRIVATE ${NTRAILER_MUJOCO_LIBRARY})
else()
  target_sources(ntrailer PRIVATE src/plant/mujoco_absent.cpp)
  message(STATUS "ntrailer: physics plant off (MuJoCo not found or NTRAILER_WITH_MUJOCO=OFF); "
                 "scripts/install-deps.sh installs libmujoco-dev")
endif()
set_source_files_properties(src/plan/planner.cpp PROPERTIES COMPILE_OPTIONS
                            "-isystem;${OMPL_INCLUDE_DIR}")
set_target_properties(ntrailer PROPERTIES POSITION_INDEPENDENT_CODE ON
                      VERSION ${PROJECT_VERSION} EXPORT_NAME ntrailer)

# Figures and animation (`ntrailer plot`): the Python package python/ntrailer/plot, run with
# Debian's interpreter (numpy, matplotlib); the build tree uses the source tree's package, an
# install tree its own copy under share/ntrailer/python.
if(Python3_EXECUTABLE)
  set(ntrailer_default_python ${Python3_EXECUTABLE})
else()
  set(ntrailer_default_python /usr/bin/python3)
endif()
set(NTRAILER_PLOT_PYTHON ${ntrailer_default_python} CACHE FILEPATH
    "Python interpreter with numpy and matplotlib that renders figures")
set(NTRAILER_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/ntrailer/python)
set_source_files_properties(src/io/plotting.cpp PROPERTIES COMPILE_DEFINITIONS
  "NTRAILER_PLOT_PYTHON=\"${NTRAILER_PLOT_PYTHON}\";NTRAILER_PYTHON_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/python\";NTRAILER_PYTHON_INSTALL_DIR=\"${NTRAILER_PYTHON_INSTALL_DIR}\";NTRAILER_INSTALL_BINDIR=\"${CMAKE_INSTALL_BINDIR}\"")

if(NTRAILER_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps/ntrailer)
endif()

if(NTRAILER_BUILD_PYTHON)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python)
endif()

# Fuzzers: libFuzzer needs clang, so fuzz/ is a project of its own, built here as an external
# project with clang (ASan + UBSan) and run by ctest (tests/CMakeLists.txt). Off in sanitizer
# builds, which already instrument everything with the other compiler.
find_program(NTRAILER_CLANGXX NAMES clang++-14 clang++)
set(ntrailer_fuzz_default OFF)
if(NTRAILER_TOP_LEVEL AND NTRAILER_CLANGXX AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(ntrailer_fuzz_default ON)
endif()
option(NTRAILER_BUILD_FUZZERS "Build the libFuzzer targets (clang) and run them in ctest"
       ${ntrailer_fuzz_default})
set(NTRAILER_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzzer runs under ctest")
if(NTRAILER_BUILD_FUZZERS)
  if(NOT NTRAILER_CLANGXX)
    message(FATAL_ERROR "NTRAILER_BUILD_FUZZERS needs clang++ (scripts/install-deps.sh)")
  endif()
  include(ExternalProject)
  ExternalProject_Add(ntrailer_fuzzers
    SOURCE_DIR ${PROJECT_SOURCE_DIR}/fuzz
    BINARY_DIR ${PROJECT_BINARY_DIR}/fuzz
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${NTRAILER_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
    BUILD_ALWAYS ON
    INSTALL_COMMAND "")
endif()

# The test suite and the benchmarks need the test-only packages (GoogleTest, Google Benchmark,
# pytest, ...); without them the library, the CLI and the Python module still build, and the
# test suite is switched off with one line saying how to get it.
if(NTRAILER_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    message(STATUS "ntrailer: tests off (GoogleTest not found); "
                   "scripts/install-deps.sh --test installs what the test suite needs")
    set(NTRAILER_BUILD_TESTS OFF)
  endif()
endif()
if(NTRAILER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(NTRAILER_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()

if(NTRAILER_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "ntrailer: benchmarks off (Google Benchmark not found); "
                   "scripts/install-deps.sh --test installs it")
  endif()
endif()

# Installation: headers, library, CMake package (find_package(ntrailer)).
install(DIRECTORY include/ntrailer DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/ntrailer/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ntrailer)
# Two components: `core` (ntrailer::core, header-only, Eigen only) and `library`
# (ntrailer::ntrailer, also yaml-cpp, nlohmann_json, Threads); find_package(ntrailer) finds both,
# find_package(ntrailer COMPONENTS core) looks for Eigen alone.
install(TARGETS ntrailer_core EXPORT ntrailerCoreTargets)
install(TARGETS ntrailer EXPORT ntrailerTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT ntrailerCoreTargets NAMESPACE ntrailer::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ntrailer)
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
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.csv" PATTERN "*.pgm")

if(NTRAILER_BUILD_APPS)
  add_executable(ntrailer_joint_limit_study tools/joint_limit_study.cpp)
  target_link_libraries(ntrailer_joint_limit_study PRIVATE ntrailer::ntrailer CLI11::CLI11
                        ntrailer_warnings)
  set_target_properties(ntrailer_joint_limit_study PROPERTIES
                        RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endif()
install(DIRECTORY python/ntrailer DESTINATION ${NTRAILER_PYTHON_INSTALL_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "*.js" PATTERN "*.css" PATTERN "*.html"
        PATTERN "__pycache__" EXCLUDE)
