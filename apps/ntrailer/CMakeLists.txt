add_executable(ntrailer_cli main.cpp cli_common.cpp cmd_run.cpp cmd_plot.cpp cmd_sweep.cpp
               cmd_compare.cpp)
set_target_properties(ntrailer_cli PROPERTIES OUTPUT_NAME ntrailer
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(ntrailer_cli PRIVATE ntrailer::ntrailer CLI11::CLI11 ntrailer_warnings)
install(TARGETS ntrailer_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
