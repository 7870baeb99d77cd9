# Runs doxygen with the project's Doxyfile on HEADER_DIR alone and passes when doxygen fails
# and names the broken @param (WARN_AS_ERROR must turn documentation errors into a failure).
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
file(READ ${DOXYFILE} config)
string(REGEX REPLACE "\nINPUT[ ]*=[^\n]*" "\nINPUT = ${HEADER_DIR}" config "${config}")
file(WRITE ${WORK_DIR}/Doxyfile "${config}")
set(ENV{NTRAILER_DOXYGEN_OUTPUT} ${WORK_DIR}/out)
execute_process(COMMAND ${DOXYGEN} ${WORK_DIR}/Doxyfile WORKING_DIRECTORY ${WORK_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "doxygen accepted a header with a broken @param:\n${out}${err}")
endif()
if(NOT err MATCHES "bad.hpp:[0-9]+: error: argument 'nope' of command @param is not found")
  message(FATAL_ERROR "doxygen failed without naming the broken @param:\n${out}${err}")
endif()
message(STATUS "doxygen refused the broken header (exit ${rc})")
