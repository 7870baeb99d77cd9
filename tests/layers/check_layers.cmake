# The layer rule for every folder (cmake -P, run by ctest; tests/layers/CMakeLists.txt).
#
#   cmake -DROOT=<source tree> -P check_layers.cmake
#
# Each folder of include/ntrailer/ and src/ may include the headers of the layers its row below
# allows, <ntrailer/LAYER/NAME.hpp>, and "quoted" private headers that lie in the same folder.
# A folder without a row, an include of a layer its row does not name, a quoted include from
# another folder and an <ntrailer/...> header that does not exist are each one error line,
# "FILE:LINE: <include>: why". The core's headers are held to a stricter rule as well
# (check_core_header.cmake: which standard headers, no exceptions).
cmake_minimum_required(VERSION 3.18)

if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<source tree> -P check_layers.cmake")
endif()

# The layer table (docs/architecture.md, Layers): FOLDER = the layers it may include. The
# real-time core includes only itself; src/core instantiates its templates for the reference
# kinds; io/ is the shell over everything, and alone may include the generated version header.
set(LAYERS_include/ntrailer/core core)
set(LAYERS_src/core core reference)
set(LAYERS_include/ntrailer/reference core reference)
set(LAYERS_include/ntrailer/path core reference path)
set(LAYERS_src/path core reference path)
set(LAYERS_include/ntrailer/testbed core reference testbed)
set(LAYERS_src/testbed core reference testbed)
set(LAYERS_include/ntrailer/guard core reference guard)
set(LAYERS_include/ntrailer/compare core reference path compare)
set(LAYERS_src/compare core reference path compare)
set(LAYERS_include/ntrailer/plant core plant)
set(LAYERS_src/plant core plant)
# The planner reads map files and writes a scenario's plan through io/ (the bounded reader, the
# scenario): until those move below it, plan/ and io/ include each other.
set(LAYERS_include/ntrailer/plan core reference path plan io)
set(LAYERS_src/plan core reference path plan io)
set(LAYERS_include/ntrailer/io core reference path testbed guard compare plan plant io
    version.hpp)
set(LAYERS_src/io core reference path testbed guard compare plan plant io version.hpp)

file(GLOB_RECURSE files RELATIVE "${ROOT}" "${ROOT}/include/ntrailer/*.hpp" "${ROOT}/src/*.hpp"
     "${ROOT}/src/*.cpp")
list(SORT files)
set(errors "")
set(checked 0)
foreach(file IN LISTS files)
  get_filename_component(folder "${file}" DIRECTORY)
  if(folder STREQUAL "include/ntrailer")
    continue()  # version.hpp.in's output and other top-level headers: no layer of their own
  endif()
  if(NOT DEFINED LAYERS_${folder})
    list(APPEND errors "${file}: ${folder}/ has no row in the layer table (check_layers.cmake)")
    continue()
  endif()
  set(allowed ${LAYERS_${folder}})
  math(EXPR checked "${checked} + 1")
  file(STRINGS "${ROOT}/${file}" lines)
  set(lineno 0)
  foreach(line IN LISTS lines)
    math(EXPR lineno "${lineno} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"]*)[>\"]")
      continue()
    endif()
    set(open "${CMAKE_MATCH_1}")
    set(inc "${CMAKE_MATCH_2}")
    if(open STREQUAL "\"")
      if(inc MATCHES "/" OR NOT EXISTS "${ROOT}/${folder}/${inc}")
        list(APPEND errors
             "${file}:${lineno}: \"${inc}\": a quoted include names a private header of the same folder")
      endif()
    elseif(inc MATCHES "^ntrailer/([a-z_]+)/[a-z_]+\\.hpp$")
      set(layer "${CMAKE_MATCH_1}")
      list(FIND allowed "${layer}" at)
      if(at EQUAL -1)
        string(REPLACE ";" ", " names "${allowed}")
        list(APPEND errors "${file}:${lineno}: <${inc}>: ${folder}/ may include ${names} only")
      elseif(NOT EXISTS "${ROOT}/include/${inc}")
        list(APPEND errors "${file}:${lineno}: <${inc}>: no such header")
      endif()
    elseif(inc MATCHES "^ntrailer/([a-z_.]+)$")
      list(FIND allowed "${CMAKE_MATCH_1}" at)
      if(at EQUAL -1)
        list(APPEND errors "${file}:${lineno}: <${inc}>: ${folder}/ may not include it")
      endif()
    elseif(inc MATCHES "^ntrailer/")
      list(APPEND errors "${file}:${lineno}: <${inc}>: not a header of a layer")
    endif()
  endforeach()
endforeach()

if(errors)
  foreach(e IN LISTS errors)
    message("${e}")  # one line each, unwrapped
  endforeach()
  list(LENGTH errors n)
  message(FATAL_ERROR "layer rule broken: ${n} error(s)")
endif()
message(STATUS "layer rule holds for ${checked} files")
