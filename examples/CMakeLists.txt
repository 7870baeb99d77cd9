# Numbered examples, each in C++ (built here) and Python (run against the module in the build
# tree). With the tests on, every one runs as a ctest test and fails when its result is wrong.
set(ntrailer_examples 01_parking 02_tracking 03_custom_loop 04_parameter_study)
foreach(ex IN LISTS ntrailer_examples)
  add_executable(example_${ex} ${ex}.cpp)
  target_link_libraries(example_${ex} PRIVATE ntrailer::ntrailer ntrailer_warnings)
  if(NTRAILER_BUILD_TESTS)
    add_test(NAME example_${ex}_cpp COMMAND example_${ex} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(example_${ex}_cpp PROPERTIES TIMEOUT 60)
    if(NTRAILER_BUILD_PYTHON)
      add_test(NAME example_${ex}_py COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${ex}.py
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(example_${ex}_py PROPERTIES TIMEOUT 60 ENVIRONMENT
                           "${NTRAILER_PYTHON_TEST_ENV}")
    endif()
  endif()
endforeach()
