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
  set_tests_properties(python_figures PROPERTIES FIXTURES_REQUIRED plot_runs TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;MPLBACKEND=Agg;NTRAILER_BIN=$<TARGET_FILE:ntrailer_cli>;NTRAILER_PLOT_RUNS=${plot_runs_dir}")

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
                         FIXTURES_REQUIRED plot_runs)
  endforeach()
  find_program(NTRAILER_NODE node)
  add_test(NAME browser_animation
           COMMAND ${NTRAILER_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/browser/animation.test.mjs)
  set_tests_properties(browser_animation PROPERTIES FIXTURES_REQUIRED browser_runs TIMEOUT 180
    ENVIRONMENT "NTRAILER_ANIMATIONS=${plot_runs_dir}/e2a/animation.html:${plot_runs_dir}/e4/animation.html:${plot_runs_dir}/n20-set-point/animation.html;NTRAILER_SCREENSHOTS=${CMAKE_CURRENT_BINARY_DIR}/browser-screenshots")
endif()
