# The comparator controllers (include/ntrailer/compare, src/compare).

# The NMPC: its tests reach the private problem (src/compare/nmpc_problem.hpp, Ipopt's TNLP) to
# check its derivatives against finite differences.
add_executable(test_nmpc test_nmpc.cpp)
target_link_libraries(test_nmpc PRIVATE ntrailer::ntrailer GTest::gtest_main PkgConfig::IPOPT
                      ntrailer_warnings)
target_include_directories(test_nmpc PRIVATE ${PROJECT_SOURCE_DIR}/src/compare)
gtest_discover_tests(test_nmpc DISCOVERY_TIMEOUT 60)
