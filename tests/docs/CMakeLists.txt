# The documentation as tests (label docs): every cpp, python and sh block of README.md and
# docs/*.md run by its tag (tests/docs/doc_blocks.py), every relative link resolved, the site
# built with mkdocs --strict, the API reference with doxygen (warnings are errors) and the
# notebook executed. New pages are picked up by the glob; editing a page reconfigures.
set(doc_py ${CMAKE_CURRENT_SOURCE_DIR}/doc_blocks.py)
set(doc_python /usr/bin/python3)
file(GLOB doc_pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
list(PREPEND doc_pages ${PROJECT_SOURCE_DIR}/README.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${doc_pages} ${doc_py})

set(doc_blocks_dir ${CMAKE_CURRENT_BINARY_DIR}/blocks)
execute_process(COMMAND ${doc_python} ${doc_py} extract --root ${PROJECT_SOURCE_DIR}
                        --out ${doc_blocks_dir} ${doc_pages}
                RESULT_VARIABLE doc_extract_rc ERROR_VARIABLE doc_extract_err)
if(NOT doc_extract_rc EQUAL 0)
  message(FATAL_ERROR "tests/docs: cannot extract the code blocks: ${doc_extract_err}")
endif()

set(doc_sh_env "PATH=$<TARGET_FILE_DIR:ntrailer_cli>:$ENV{PATH}"
               "NTRAILER_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "MPLBACKEND=Agg")
set(doc_python_env ${NTRAILER_PYTHON_TEST_ENV} "NTRAILER_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                   "PATH=$<TARGET_FILE_DIR:ntrailer_cli>:$ENV{PATH}")

file(STRINGS ${doc_blocks_dir}/manifest.txt doc_blocks)
foreach(entry IN LISTS doc_blocks)
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 0 lang)
  list(GET fields 1 page)
  list(GET fields 2 line)
  list(GET fields 3 file)
  set(test_name "docs.${page}:${line}.${lang}")
  if(lang STREQUAL "cpp")
    string(MAKE_C_IDENTIFIER "doc_${page}_${line}" exe)
    add_executable(${exe} ${file})
    target_link_libraries(${exe} PRIVATE ntrailer::ntrailer ntrailer_warnings)
    add_test(NAME ${test_name}
             COMMAND ${doc_python} ${doc_py} run --lang cpp --page ${page} --line ${line}
                     --exe $<TARGET_FILE:${exe}> ${file})
    set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "${doc_sh_env}")
  elseif(lang STREQUAL "python")
    if(NOT NTRAILER_BUILD_PYTHON)
      continue()
    endif()
    add_test(NAME ${test_name}
             COMMAND ${Python_EXECUTABLE} ${doc_py} run --lang python --page ${page}
                     --line ${line} ${file})
    set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "${doc_python_env}")
  else()
    add_test(NAME ${test_name}
             COMMAND ${doc_python} ${doc_py} run --lang sh --page ${page} --line ${line} ${file})
    set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "${doc_sh_env}")
  endif()
  set_tests_properties(${test_name} PROPERTIES LABELS docs TIMEOUT 120)
endforeach()

# The extractor, the runner and the link check on fixture pages (blocks that must fail).
add_test(NAME docs.runner_fixtures
         COMMAND ${doc_python} ${CMAKE_CURRENT_SOURCE_DIR}/test_doc_blocks.py)
set_tests_properties(docs.runner_fixtures PROPERTIES LABELS docs)

add_test(NAME docs.links COMMAND ${doc_python} ${doc_py} links --root ${PROJECT_SOURCE_DIR}
                                 ${doc_pages})
set_tests_properties(docs.links PROPERTIES LABELS docs)

find_program(NTRAILER_MKDOCS mkdocs)
if(NTRAILER_MKDOCS)
  add_test(NAME docs.site
           COMMAND ${NTRAILER_MKDOCS} build --strict --quiet
                   --config-file ${PROJECT_SOURCE_DIR}/mkdocs.yml
                   --site-dir ${CMAKE_CURRENT_BINARY_DIR}/site)
  set_tests_properties(docs.site PROPERTIES LABELS docs TIMEOUT 120)
else()
  message(STATUS "ntrailer: mkdocs not found, the docs site test is not registered")
endif()

find_program(NTRAILER_DOXYGEN doxygen)
if(NTRAILER_DOXYGEN)
  add_test(NAME docs.api_reference COMMAND ${NTRAILER_DOXYGEN} ${PROJECT_SOURCE_DIR}/Doxyfile
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.api_reference PROPERTIES LABELS docs TIMEOUT 120
    ENVIRONMENT "NTRAILER_DOXYGEN_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/api")
  # The same configuration fails on a header with a documentation error.
  add_test(NAME docs.api_reference_refuses_bad_header
           COMMAND ${CMAKE_COMMAND} -DDOXYGEN=${NTRAILER_DOXYGEN}
                   -DDOXYFILE=${PROJECT_SOURCE_DIR}/Doxyfile
                   -DHEADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/bad_header
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/api-bad
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/doxygen_must_fail.cmake)
  set_tests_properties(docs.api_reference_refuses_bad_header PROPERTIES LABELS docs)
else()
  message(STATUS "ntrailer: doxygen not found, the API reference test is not registered")
endif()

find_program(NTRAILER_NBCONVERT jupyter-nbconvert)
if(NTRAILER_NBCONVERT AND NTRAILER_BUILD_PYTHON)
  add_test(NAME docs.notebook_parameter_study
           COMMAND ${NTRAILER_NBCONVERT} --to notebook --execute
                   --ExecutePreprocessor.timeout=120 --ExecutePreprocessor.kernel_name=python3
                   --output-dir ${CMAKE_CURRENT_BINARY_DIR}/notebooks
                   ${PROJECT_SOURCE_DIR}/examples/notebooks/parameter_study.ipynb)
  set_tests_properties(docs.notebook_parameter_study PROPERTIES LABELS docs TIMEOUT 180
    ENVIRONMENT "${doc_python_env};PYDEVD_DISABLE_FILE_VALIDATION=1")
endif()
