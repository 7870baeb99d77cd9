# The core-header rule, for one header (cmake -P, run by ctest; tests/layers/CMakeLists.txt).
#
#   cmake -DHEADER=<core header> -DINCLUDE_DIR=<include/> [-DCXX=<compiler> -DWORK_DIR=<dir>
#         "-DEIGEN_DIRS=<dirs>"] -P check_core_header.cmake
#   cmake -DSOURCE=<file.cpp> -DINCLUDE_DIR=... -DCXX=... -DWORK_DIR=... ... -P check_core_header.cmake
#     compiles SOURCE (instead of a header alone) with the same flags, e.g. one that instantiates
#     the core's templates, since a template's body is only checked when it is instantiated.
#
# (b) The include rule. A header under include/ntrailer/core/ may include only
#   - another core header, <ntrailer/core/NAME.hpp>, that exists;
#   - Eigen, <Eigen/...>;
#   - a standard header from ALLOWED below: none of them allocates, throws, does I/O or threads;
#   - and, only inside an `#if NTRAILER_HAS_EXCEPTIONS` block (not its #else), a standard header
#     from ALLOWED_WITH_EXCEPTIONS: what the one error type needs (strings, exceptions).
# Anything else is refused: another layer's header (reference/, path/, testbed/, guard/, io/),
# a "quoted" include, <fstream>, <iostream>, <thread>, <filesystem>, <vector>, <stdexcept> outside
# the guard, ... The rule is an allow list, so a new standard header is a decision made here.
#
# (a) With CXX given, a translation unit that includes only HEADER is compiled with
# -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Werror (and Eigen): the header stands alone
# and needs neither exceptions nor RTTI.
cmake_minimum_required(VERSION 3.18)

set(ALLOWED algorithm array cassert cfloat climits cmath cstddef cstdint cstdlib cstring limits
            numeric optional tuple type_traits utility)
set(ALLOWED_WITH_EXCEPTIONS charconv exception memory new stdexcept string string_view)

if(NOT (HEADER OR SOURCE) OR NOT INCLUDE_DIR)
  message(FATAL_ERROR "usage: cmake -DHEADER=... -DINCLUDE_DIR=... -P check_core_header.cmake")
endif()
if(SOURCE)
  get_filename_component(name "${SOURCE}" NAME)
  set(lines "")
else()
  get_filename_component(name "${HEADER}" NAME)
  file(STRINGS "${HEADER}" lines)
endif()
set(stack "")  # one entry per open #if: EXC (the exceptions branch), NOEXC, OTHER
set(lineno 0)
set(errors "")
foreach(line IN LISTS lines)
  math(EXPR lineno "${lineno} + 1")
  if(line MATCHES "^[ \t]*#[ \t]*(if|ifdef|ifndef)[ \t]+(.*)$")
    if(CMAKE_MATCH_1 STREQUAL "if" AND CMAKE_MATCH_2 MATCHES "^NTRAILER_HAS_EXCEPTIONS[ \t]*(//.*)?$")
      list(APPEND stack EXC)
    else()
      list(APPEND stack OTHER)
    endif()
  elseif(line MATCHES "^[ \t]*#[ \t]*(else|elif)")
    list(LENGTH stack n)
    if(n EQUAL 0)
      list(APPEND errors "${name}:${lineno}: #${CMAKE_MATCH_1} without #if")
    else()
      math(EXPR last "${n} - 1")
      list(GET stack ${last} top)
      if(top STREQUAL "EXC")
        list(REMOVE_AT stack ${last})
        list(APPEND stack NOEXC)
      endif()
    endif()
  elseif(line MATCHES "^[ \t]*#[ \t]*endif")
    list(LENGTH stack n)
    if(n GREATER 0)
      math(EXPR last "${n} - 1")
      list(REMOVE_AT stack ${last})
    endif()
  elseif(line MATCHES "^[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"]*)[>\"]")
    set(open "${CMAKE_MATCH_1}")
    set(inc "${CMAKE_MATCH_2}")
    list(FIND stack EXC guarded)
    if(open STREQUAL "\"")
      list(APPEND errors "${name}:${lineno}: \"${inc}\": use <...> includes")
    elseif(inc MATCHES "^ntrailer/core/[a-z_]+\\.hpp$")
      if(NOT EXISTS "${INCLUDE_DIR}/${inc}")
        list(APPEND errors "${name}:${lineno}: <${inc}>: no such core header")
      endif()
    elseif(inc MATCHES "^ntrailer/")
      list(APPEND errors "${name}:${lineno}: <${inc}>: the core includes no other layer")
    elseif(inc MATCHES "^Eigen/")
      # Eigen: the core's one dependency
    elseif(inc IN_LIST ALLOWED)
      # a standard header that neither allocates, throws, does I/O nor threads
    elseif(inc IN_LIST ALLOWED_WITH_EXCEPTIONS)
      if(guarded EQUAL -1)
        list(APPEND errors
             "${name}:${lineno}: <${inc}>: only inside an #if NTRAILER_HAS_EXCEPTIONS block")
      endif()
    else()
      list(APPEND errors "${name}:${lineno}: <${inc}>: not a header the core may include")
    endif()
  endif()
endforeach()

if(errors)
  list(JOIN errors "\n" text)
  message("${text}")  # unwrapped, one line each
  message(FATAL_ERROR "core-header rule broken")
endif()

if(CXX)
  file(MAKE_DIRECTORY "${WORK_DIR}")
  if(SOURCE)
    set(rel "${name}")
    set(tu "${SOURCE}")
  else()
    file(RELATIVE_PATH rel "${INCLUDE_DIR}" "${HEADER}")
    set(tu "${WORK_DIR}/${name}.cpp")
    file(WRITE "${tu}" "#include <${rel}>\n")
  endif()
  set(eigen_flags "")
  foreach(d IN LISTS EIGEN_DIRS)
    list(APPEND eigen_flags -isystem "${d}")
  endforeach()
  execute_process(
    COMMAND "${CXX}" -std=c++17 -fno-exceptions -fno-rtti -Wall -Wextra -Wpedantic -Werror
            -I "${INCLUDE_DIR}" ${eigen_flags} -c "${tu}" -o "${WORK_DIR}/${name}.o"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${rel} does not compile with -fno-exceptions -fno-rtti:\n${out}${err}")
  endif()
endif()
if(CXX)
  message(STATUS "${name}: includes ok; compiles with -fno-exceptions -fno-rtti")
else()
  message(STATUS "${name}: includes ok")
endif()
