# Test fixture: simulates each scenario into OUT_DIR/<name> with the ntrailer tool.
#   cmake -DNTRAILER=<binary> -DOUT_DIR=<dir> "-DSCENARIOS=e1a;e4;path/to/file.yaml" -P make_runs.cmake
foreach(s IN LISTS SCENARIOS)
  get_filename_component(name ${s} NAME_WE)
  execute_process(COMMAND ${NTRAILER} simulate ${s} -o ${OUT_DIR}/${name} --force -q
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "ntrailer simulate ${s} failed (${rc})")
  endif()
endforeach()
