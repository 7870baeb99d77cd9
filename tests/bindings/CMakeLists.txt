# Tests of the compiled Python module (the pure-Python subpackages have tests of their own):
# pytest under Debian's interpreter (the one pybind11 built for), one ctest test per file,
# against the package assembled in the build tree.
set(ntrailer_pytest_env ${NTRAILER_PYTHON_TEST_ENV} "NTRAILER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
if(TARGET ntrailer_cli)
  list(APPEND ntrailer_pytest_env "NTRAILER_CLI=$<TARGET_FILE:ntrailer_cli>")
endif()
foreach(name api cli_parity compare coverage distributed errors hostile leaks package plot_result
             round_trip sweep)
  add_test(NAME python_${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_${name} PROPERTIES ENVIRONMENT "${ntrailer_pytest_env}" TIMEOUT 120)
endforeach()

# pip install into a fresh venv, as the README says: a full rebuild, hence opt-in.
option(NTRAILER_TEST_PIP_INSTALL "Test `pip install .` into a fresh venv (slow: rebuilds)" OFF)
if(NTRAILER_TEST_PIP_INSTALL)
  add_test(NAME python_pip_install COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-pip-install.sh)
  set_tests_properties(python_pip_install PROPERTIES TIMEOUT 900)
endif()
