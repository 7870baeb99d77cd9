# Test: the install tree renders on its own. Installs the build into PREFIX, copies a run and
# runs PREFIX/bin/ntrailer plot on it, which must use PREFIX's copy of the Python package.
#   cmake -DBUILD_DIR=... -DPREFIX=... -DRUN=<run dir> -P plot_install_tree.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                OUTPUT_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
set(pkg ${PREFIX}/share/ntrailer/python/ntrailer/plot)
foreach(f __main__.py figures.py animation.py animation.js animation.css animation_template.html)
  if(NOT EXISTS ${pkg}/${f})
    message(FATAL_ERROR "${pkg}/${f}: not installed")
  endif()
endforeach()
set(run ${PREFIX}/run)
unset(ENV{PYTHONDONTWRITEBYTECODE})  # the cache it leaves shows which package ran (below)
file(COPY ${RUN}/trajectory.csv ${RUN}/summary.json DESTINATION ${run})
execute_process(COMMAND ${PREFIX}/bin/ntrailer plot ${run} --format png RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed ntrailer plot failed (${rc}): ${err}")
endif()
foreach(f task_space.png time_plots.png animation.html)
  if(NOT EXISTS ${run}/${f})
    message(FATAL_ERROR "${run}/${f}: not written")
  endif()
endforeach()
# the installed package wrote them: its bytecode cache appears next to it
if(NOT EXISTS ${pkg}/__pycache__)
  message(FATAL_ERROR "the installed package was not used (no ${pkg}/__pycache__)")
endif()
message(STATUS "${out}")
