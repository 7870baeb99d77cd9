find_package(GTest REQUIRED)
include(GoogleTest)

# The compiled Python module's tests (pytest).
if(NTRAILER_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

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

# The core-header rule (tests/layers/check_core_header.cmake).
add_subdirectory(layers)

ntrailer_add_gtest(test_regression regression/test_reference_runs.cpp)
# The physics plant (MuJoCo); its MuJoCo cases skip themselves in a build without it.
ntrailer_add_gtest(test_plant plant/test_plant.cpp)
ntrailer_add_gtest(test_unit
  unit/test_angles.cpp
  unit/test_controller.cpp
  unit/test_error.cpp
  unit/test_kinematics.cpp
  unit/test_reference.cpp
  unit/test_scaling.cpp
  unit/test_vfo.cpp)
ntrailer_add_gtest(test_property property/test_properties.cpp)
ntrailer_add_gtest(test_paper_scenarios regression/test_paper_scenarios.cpp)
ntrailer_add_gtest(test_scenario_errors scenario/test_scenario_errors.cpp
  scenario/test_comparator_schema.cpp)
ntrailer_add_gtest(test_scenario_io io/test_scenario_roundtrip.cpp)
ntrailer_add_gtest(test_sweep_regression io/test_sweep_regression.cpp)
if(TARGET ntrailer_cli)
  # Sweeps split for batch schedulers: --shard K/M and merge give the unsharded bytes; --run I.
  add_test(NAME sweep_shards COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/io/sweep_shards_test.sh
                                     $<TARGET_FILE:ntrailer_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sweep_shards PROPERTIES TIMEOUT 300)
  # The same through a real scheduler: a one-node Slurm started by the test (slurm-wlm, munge).
  # The same compiled code as sweep_shards, hence release only.
  add_test(NAME slurm_shards COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster/slurm_shards_test.sh
                                     $<TARGET_FILE:ntrailer_cli>)
  set_tests_properties(slurm_shards PROPERTIES LABELS "cluster;release-only" TIMEOUT 120)
endif()
if(TARGET ntrailer_cli)
  ntrailer_add_gtest(test_cli cli/test_cli.cpp)
  target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
  add_dependencies(test_cli ntrailer_cli)
  ntrailer_add_gtest(test_compare io/test_compare.cpp)
  target_compile_definitions(test_compare PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
  add_dependencies(test_compare ntrailer_cli)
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
ntrailer_add_gtest(test_joint_filter guard/test_joint_filter.cpp unit/allocation_counter.cpp)
add_subdirectory(compare)
ntrailer_add_gtest(test_plotting unit/test_plotting.cpp)

# Figures and animation: runs of every paper scenario (plus 1- and 20-trailer vehicles) made once,
# then the Python renderer checked with pytest and animation.html played in headless Chromium.
if(TARGET ntrailer_cli)
  set(plot_runs_dir ${CMAKE_CURRENT_BINARY_DIR}/plot-runs)
  set(plot_scenarios ${NTRAILER_SCENARIOS} ${CMAKE_CURRENT_SOURCE_DIR}/data/n1-tracking.yaml
                     ${CMAKE_CURRENT_SOURCE_DIR}/data/n20-set-point.yaml)
  add_test(NAME plot_runs_setup
           COMMAND ${CMAKE_COMMAND} -DNTRAILER=$<TARGET_FILE:ntrailer_cli> -DOUT_DIR=${plot_runs_dir}
                   "-DSCENARIOS=${plot_scenarios}" -P ${CMAKE_CURRENT_SOURCE_DIR}/make_runs.cmake)
  set_tests_properties(plot_runs_setup PROPERTIES FIXTURES_SETUP plot_runs)

  add_test(NAME python_figures
           COMMAND ${NTRAILER_PLOT_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/plot)
  # Tests that read the shared runs and write next to them take turns (ctest -j).
  set_tests_properties(python_figures PROPERTIES FIXTURES_REQUIRED plot_runs TIMEOUT 300
    RESOURCE_LOCK plot_runs
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;MPLBACKEND=Agg;NTRAILER_BIN=$<TARGET_FILE:ntrailer_cli>;NTRAILER_PLOT_RUNS=${plot_runs_dir}")

  # Hostile inputs through the CLI, the plot entry points and (when built) the Python module:
  # tests/adversarial states each case's outcome; xfail marks the classes still open.
  if(NTRAILER_BUILD_PYTHON)
    set(adversarial_env ${NTRAILER_PYTHON_TEST_ENV})
  else()
    set(adversarial_env "PYTHONPATH=${PROJECT_SOURCE_DIR}/python" "MPLBACKEND=Agg")
  endif()
  add_test(NAME adversarial
           COMMAND ${NTRAILER_PLOT_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/adversarial/test_adversarial.py)
  set_tests_properties(adversarial PROPERTIES TIMEOUT 400
    ENVIRONMENT "${adversarial_env};NTRAILER_BIN=$<TARGET_FILE:ntrailer_cli>")
  # Round three: files the tool wrote and reads back, fingerprinted data files, messages,
  # Python sweeps fed a wrong client result (about 30 s).
  add_test(NAME adversarial_round3
           COMMAND ${NTRAILER_PLOT_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/adversarial/test_round3.py)
  set_tests_properties(adversarial_round3 PROPERTIES TIMEOUT 400
    ENVIRONMENT "${adversarial_env};NTRAILER_BIN=$<TARGET_FILE:ntrailer_cli>")

  # An installed tree renders with its own copy of the package.
  add_test(NAME plot_install_tree
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/plot-install -DRUN=${plot_runs_dir}/e1b
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_install_tree.cmake)
  set_tests_properties(plot_install_tree PROPERTIES FIXTURES_REQUIRED plot_runs)

  # The animations: e4 through the CLI as a user makes it, the others with the module alone.
  add_test(NAME browser_animation_setup_e4
           COMMAND $<TARGET_FILE:ntrailer_cli> plot ${plot_runs_dir}/e4 --format png -q)
  foreach(run e2a n20-set-point)
    add_test(NAME browser_animation_setup_${run}
             COMMAND ${NTRAILER_PLOT_PYTHON} -m ntrailer.plot ${plot_runs_dir}/${run} --no-figures -q)
    set_tests_properties(browser_animation_setup_${run} PROPERTIES
                         ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
  endforeach()
  foreach(run e2a e4 n20-set-point)
    set_tests_properties(browser_animation_setup_${run} PROPERTIES FIXTURES_SETUP browser_runs
                         FIXTURES_REQUIRED plot_runs RESOURCE_LOCK plot_runs)
  endforeach()
  find_program(NTRAILER_NODE node)
  add_test(NAME browser_animation
           COMMAND ${NTRAILER_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/browser/animation.test.mjs)
  set_tests_properties(browser_animation PROPERTIES FIXTURES_REQUIRED browser_runs TIMEOUT 180
    ENVIRONMENT "NTRAILER_ANIMATIONS=${plot_runs_dir}/e2a/animation.html:${plot_runs_dir}/e4/animation.html:${plot_runs_dir}/n20-set-point/animation.html;NTRAILER_SCREENSHOTS=${CMAKE_CURRENT_BINARY_DIR}/browser-screenshots")
endif()

# The microcontroller build, checked from the host: the host float reference of the firmware's
# two loops (E2A, and E2A with joint limits inside the joint guard), then a script that
# cross-builds both firmware images, runs each in qemu-system-arm (with the instruction-counting
# plugin) and compares each with its host reference.
add_executable(e2a_host_reference firmware/e2a_host_reference.cpp)
target_link_libraries(e2a_host_reference PRIVATE ntrailer::ntrailer ntrailer_warnings)
target_compile_definitions(e2a_host_reference
                           PRIVATE NTRAILER_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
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

# Guarantees: the step cannot be broken (unit hazards and a seeded random campaign).
ntrailer_add_gtest(test_step_safety property/test_step_safety.cpp)
# The step's and the loop's short cuts equal the general code bit for bit (seeded).
ntrailer_add_gtest(test_step_paths property/test_step_paths.cpp)

# Guarantees: broken scenario files through the CLI binary, with their exact messages.
ntrailer_add_gtest(test_bad_scenarios cli/test_bad_scenarios.cpp)
target_compile_definitions(test_bad_scenarios PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_bad_scenarios ntrailer_cli)
ntrailer_add_gtest(test_new cli/test_new.cpp)
target_compile_definitions(test_new PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_new ntrailer_cli)
ntrailer_add_gtest(test_outputs cli/test_outputs.cpp)
target_compile_definitions(test_outputs PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_outputs ntrailer_cli)
# One way to write a directory: every writing command raced, run out of disk and killed as
# real processes (io/dir_writer.hpp).
add_executable(test_writers cli/test_writers.cpp)
target_link_libraries(test_writers PRIVATE ntrailer::ntrailer GTest::gtest_main ntrailer_warnings)
target_compile_definitions(test_writers PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_writers ntrailer_cli)
# Plot's figures take seconds each under matplotlib: its writer tests are labelled slow.
gtest_discover_tests(test_writers DISCOVERY_TIMEOUT 60 TEST_FILTER "-*/plot"
                     TEST_LIST test_writers_fast PROPERTIES TIMEOUT 300)
gtest_discover_tests(test_writers DISCOVERY_TIMEOUT 60 TEST_FILTER "*/plot"
                     TEST_LIST test_writers_plot PROPERTIES LABELS "slow" TIMEOUT 600)
# One error of each kind through the CLI: its exit code and its one line.
ntrailer_add_gtest(test_exit_codes cli/test_exit_codes.cpp)
target_compile_definitions(test_exit_codes PRIVATE NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(test_exit_codes ntrailer_cli)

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
  foreach(target scenario_loader control_step validate_simulate)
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

# Testbed: sensors, estimator, actuators, model errors, seeds, sweeps and the paper's findings.
ntrailer_add_gtest(test_testbed_models testbed/test_testbed_models.cpp)
ntrailer_add_gtest(test_estimation testbed/test_estimation.cpp)
ntrailer_add_gtest(test_testbed_runs testbed/test_testbed_runs.cpp)
ntrailer_add_gtest(test_sweep testbed/test_sweep.cpp)
add_test(NAME sweep_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/testbed/sweep_cli_test.sh
         $<TARGET_FILE:ntrailer_cli>)
ntrailer_add_gtest(test_findings testbed/test_findings.cpp)
ntrailer_add_gtest(test_references unit/test_references.cpp unit/allocation_counter.cpp)
ntrailer_add_gtest(test_path unit/test_path.cpp)
# The comparison study's scripts (docs/comparison.md): the report generator and the tuning
# scorer on fixture data, and the CI-size study through `ntrailer compare` (skipped, exit 77,
# by a build without it).
if(TARGET ntrailer_cli)
  add_test(NAME comparison_scripts
           COMMAND ${NTRAILER_PLOT_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/study)
  add_test(NAME comparison_study_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/study/comparison_study_smoke.sh
                   $<TARGET_FILE:ntrailer_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(comparison_study_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
# What a ROS 2 / Nav2 adapter needs from the library (integrations/ros2/, docs/ros2.md).
ntrailer_add_gtest(test_path_adapter path/test_plan_update.cpp path/test_plan_frames.cpp
                   path/test_goal_check.cpp)
ntrailer_add_gtest(test_run_loop io/test_run_loop.cpp unit/allocation_counter.cpp)
# trajectory.csv formatted in chunks: the same bytes as value by value, bit-exact read back.
ntrailer_add_gtest(test_output io/test_output.cpp)
# The metrics table and the success rule: summary.json, runs.csv and comparison.csv agree.
ntrailer_add_gtest(test_metrics io/test_metrics.cpp)
target_link_libraries(test_metrics PRIVATE nlohmann_json::nlohmann_json)
# Truthful outputs: warnings that hold, and summary.json's table of trajectory.csv's columns.
ntrailer_add_gtest(test_truthful_outputs io/test_scenario_warnings.cpp
                   io/test_trajectory_columns.cpp)
target_link_libraries(test_truthful_outputs PRIVATE nlohmann_json::nlohmann_json)
ntrailer_add_gtest(test_controller_interface unit/test_controller_interface.cpp
                   unit/allocation_counter.cpp)
ntrailer_add_gtest(test_input unit/test_input.cpp)
# validate <=> simulate: seeded random scenarios and sweep files near every limit of the schema.
if(TARGET ntrailer_cli)
  ntrailer_add_gtest(test_validate_simulate io/test_validate_simulate.cpp)
  target_link_libraries(test_validate_simulate PRIVATE ${NTRAILER_YAML_TARGET})
  target_compile_definitions(test_validate_simulate PRIVATE
                             NTRAILER_CLI="$<TARGET_FILE:ntrailer_cli>")
  add_dependencies(test_validate_simulate ntrailer_cli)
  if(CMAKE_CXX_FLAGS MATCHES "sanitize")
    target_compile_definitions(test_validate_simulate PRIVATE NTRAILER_PROPERTY_SANITIZED)
  endif()
endif()

# The documentation as tests: README and docs/ code blocks, links, the site, the API reference
# and the notebook (label docs; the release stage only: they exercise no compiled code of ours
# that the other tests do not run under the sanitizers).
if(TARGET ntrailer_cli AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_subdirectory(docs)
endif()

# The comparators of controller.type (compare/): LQR and pure pursuit.
ntrailer_add_gtest(test_lqr compare/test_lqr.cpp compare/allocation_counter.cpp)
ntrailer_add_gtest(test_pure_pursuit compare/test_pure_pursuit.cpp compare/allocation_counter.cpp)

# The planner: maps, footprints, joint limits, plans and their refusals (tests/plan).
ntrailer_add_gtest(test_plan plan/test_planner.cpp plan/test_plan_scenario.cpp)
# The shipped example maps planned and driven, footprints checked at every instant (minutes).
add_executable(test_plan_maps plan/test_plan_maps.cpp)
target_link_libraries(test_plan_maps PRIVATE ntrailer::ntrailer GTest::gtest_main ntrailer_warnings)
target_compile_definitions(test_plan_maps PRIVATE
  NTRAILER_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
gtest_discover_tests(test_plan_maps DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "slow;release-only"
                     TIMEOUT 600)
