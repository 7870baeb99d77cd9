add_executable(ntrailer_cli main.cpp cli_common.cpp cmd_run.cpp cmd_plot.cpp cmd_sweep.cpp
               cmd_compare.cpp cmd_plan.cpp)
set_target_properties(ntrailer_cli PROPERTIES OUTPUT_NAME ntrailer
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(ntrailer_cli PRIVATE ntrailer::ntrailer CLI11::CLI11 ntrailer_warnings)
install(TARGETS ntrailer_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Start-up: linked against the shared libraries, the dynamic loader maps 19 of them (Ipopt,
# MUMPS, LAPACK, BLAS, gfortran, yaml-cpp, libstdc++ ...) and resolves their symbols on every
# `ntrailer` call, about 5 ms of CPU per process here (docs/performance.md). The static archives
# of the same Debian packages are linked first instead, so the shared ones supply nothing and
# --as-needed drops them; Scotch (MUMPS's ordering) and libc have no archive and stay shared.
# Only where every archive exists, and not in sanitizer builds (their runtime must provide
# operator new and the C++ runtime itself).
set(ntrailer_static_cli_default OFF)
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  set(ntrailer_static_cli_default ON)
endif()
option(NTRAILER_STATIC_CLI
       "Link the CLI with the static archives of libstdc++, yaml-cpp, Ipopt and MUMPS (start-up)"
       ${ntrailer_static_cli_default})
if(NTRAILER_STATIC_CLI)
  set(ntrailer_cli_archives)
  foreach(lib yaml-cpp ipopt dmumps_seq mumps_common_seq pord_seq mpiseq_seq lapack blas)
    find_library(NTRAILER_STATIC_${lib} NAMES lib${lib}.a)
    list(APPEND ntrailer_cli_archives ${NTRAILER_STATIC_${lib}})
  endforeach()
  foreach(lib gfortran quadmath)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${lib}.a
                    OUTPUT_VARIABLE ntrailer_archive OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT IS_ABSOLUTE "${ntrailer_archive}")
      set(ntrailer_archive NTRAILER_STATIC_${lib}-NOTFOUND)
    endif()
    list(APPEND ntrailer_cli_archives ${ntrailer_archive})
  endforeach()
  foreach(lib esmumps scotch scotcherr)
    find_library(NTRAILER_SHARED_${lib} NAMES ${lib}-7.0 ${lib})
    list(APPEND ntrailer_cli_archives ${NTRAILER_SHARED_${lib}})
  endforeach()
  if(ntrailer_cli_archives MATCHES "NOTFOUND")
    message(STATUS "ntrailer CLI: shared libraries (a static archive is missing: "
                   "${ntrailer_cli_archives})")
  else()
    message(STATUS "ntrailer CLI: static libstdc++, yaml-cpp, Ipopt and MUMPS")
    target_link_libraries(ntrailer_cli PRIVATE ${ntrailer_cli_archives})
    target_link_options(ntrailer_cli PRIVATE -static-libstdc++ -static-libgcc
                        -Wl,--as-needed)
  endif()
endif()
