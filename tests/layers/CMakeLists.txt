# Layers you can see in the tree: the real-time core (include/ntrailer/core/) includes nothing
# that allocates, throws, does I/O or belongs to a layer above it, and compiles without
# exceptions and RTTI. check_core_header.cmake states the rule; one test per core header.
file(GLOB ntrailer_core_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/ntrailer/core/*.hpp)
set(layers_args -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -DCXX=${CMAKE_CXX_COMPILER}
                "-DEIGEN_DIRS=$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>"
                -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work)
foreach(header IN LISTS ntrailer_core_headers)
  get_filename_component(stem ${header} NAME_WE)
  add_test(NAME layers.core_header.${stem}
           COMMAND ${CMAKE_COMMAND} -DHEADER=${header} ${layers_args}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_header.cmake)
endforeach()

add_test(NAME layers.core_instantiated_without_exceptions
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/core_without_exceptions.cpp
                 ${layers_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_header.cmake)

# The rule itself: a header that breaks it in every way is refused, each way named.
add_test(NAME layers.core_rule_rejects_a_bad_header
         COMMAND ${CMAKE_COMMAND} -DHEADER=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/bad_core_header.hpp
                 -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_header.cmake)
set_tests_properties(layers.core_rule_rejects_a_bad_header PROPERTIES WILL_FAIL ON)
add_test(NAME layers.core_rule_names_each_violation
         COMMAND ${CMAKE_COMMAND} -DHEADER=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/bad_core_header.hpp
                 -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_header.cmake)
set_tests_properties(layers.core_rule_names_each_violation PROPERTIES PASS_REGULAR_EXPRESSION
  "bad_core_header.hpp:5: <ntrailer/io/output.hpp>: the core includes no other layer\nbad_core_header.hpp:6: <fstream>: not a header the core may include\nbad_core_header.hpp:7: <stdexcept>: only inside an #if NTRAILER_HAS_EXCEPTIONS block\nbad_core_header.hpp:8: \"local.hpp\": use <...> includes\nbad_core_header.hpp:13: <memory>: only inside an #if NTRAILER_HAS_EXCEPTIONS block")

# Every folder of include/ntrailer/ and src/ against its row of the layer table
# (check_layers.cmake), and the rule itself on a tree that breaks it in each way.
add_test(NAME layers.every_folder_includes_only_its_layers
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME layers.folder_rule_names_each_violation
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/tree -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers.folder_rule_names_each_violation PROPERTIES WILL_FAIL ON)
add_test(NAME layers.folder_rule_rejects_a_leak
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/tree -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers.folder_rule_rejects_a_leak PROPERTIES PASS_REGULAR_EXPRESSION
  "include/ntrailer/guard/guard_fixture.hpp:3: <ntrailer/guard/no_such_header.hpp>: no such header\nsrc/experiment/plan_fixture.cpp: src/experiment/ has no row in the layer table \\(check_layers.cmake\\)\nsrc/path/leak_fixture.cpp:3: <ntrailer/io/input.hpp>: src/path/ may include core, reference, path only\nsrc/path/leak_fixture.cpp:4: \"../io/yaml_reader.hpp\": a quoted include names a private header of the same folder")
