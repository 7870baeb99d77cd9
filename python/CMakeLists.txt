# The Python package `ntrailer`: the compiled module ntrailer._ntrailer plus the pure-Python
# sources of python/ntrailer/, assembled in ${PROJECT_BINARY_DIR}/python so that
#   PYTHONPATH=build/<preset>/python /usr/bin/python3 -c "import ntrailer"
# works straight after the normal build. setup.py drives the same target for pip.
# NO_EXTRAS: no LTO, which tripled the build time for no measurable gain in a shell.
pybind11_add_module(
  _ntrailer MODULE NO_EXTRAS
  src/module.cpp
  src/common.cpp
  src/bind_core.cpp
  src/bind_reference.cpp
  src/bind_testbed.cpp
  src/bind_path.cpp
  src/bind_guard.cpp
  src/bind_scenario.cpp
  src/bind_sweep.cpp
  src/bind_compare.cpp)
target_link_libraries(_ntrailer PRIVATE ntrailer::ntrailer ntrailer_warnings)
# GCC 12 reports a false -Wmaybe-uninitialized inside pybind11 2.10's Eigen caster
# (pybind11/eigen/matrix.h, a fixed-size vector assigned from its own temporary).
target_compile_options(_ntrailer PRIVATE -Wno-maybe-uninitialized)
set(NTRAILER_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(_ntrailer PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${NTRAILER_PYTHON_DIR}/ntrailer)

# Everything else under python/ntrailer (pure-Python sources and subpackages such as
# ntrailer.plot with their data files, stubs, py.typed), copied next to the module whenever a
# file changes or appears.
file(GLOB_RECURSE ntrailer_py_sources CONFIGURE_DEPENDS
     RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/ntrailer/*)
set(ntrailer_py_outputs "")
foreach(f IN LISTS ntrailer_py_sources)
  if(f MATCHES "__pycache__|\\.pyc$|\\.so$")
    continue()
  endif()
  add_custom_command(
    OUTPUT ${NTRAILER_PYTHON_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f}
            ${NTRAILER_PYTHON_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f} VERBATIM)
  list(APPEND ntrailer_py_outputs ${NTRAILER_PYTHON_DIR}/${f})
endforeach()
add_custom_target(ntrailer_python_sources ALL DEPENDS ${ntrailer_py_outputs})
add_dependencies(_ntrailer ntrailer_python_sources)

# The environment every Python test and example runs in: the package in the build tree and,
# in a sanitizer build, the ASan runtime loaded first (the interpreter itself is not
# instrumented; its own leaks at exit are not ours) together with libstdc++, without which
# ASan's __cxa_throw interceptor finds nothing to forward to and aborts on the first throw.
set(ntrailer_python_env "PYTHONPATH=${NTRAILER_PYTHON_DIR}" "MPLBACKEND=Agg"
    "PYTHONDONTWRITEBYTECODE=1")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE ntrailer_asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE ntrailer_cxx_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND ntrailer_python_env "LD_PRELOAD=${ntrailer_asan_runtime}:${ntrailer_cxx_runtime}"
       "ASAN_OPTIONS=detect_leaks=0" "NTRAILER_SANITIZED=1")
endif()
set(NTRAILER_PYTHON_TEST_ENV "${ntrailer_python_env}" CACHE INTERNAL "")
