# A user project of the real-time core only: find_package(ntrailer COMPONENTS core) must need
# Eigen alone, so run_consumer_test.cmake configures it with yaml-cpp and nlohmann_json
# disabled (CMAKE_DISABLE_FIND_PACKAGE_*): a config that still looked for them would fail here.
cmake_minimum_required(VERSION 3.18)
project(ntrailer_consumer_core LANGUAGES CXX)
find_package(ntrailer 0.2 REQUIRED COMPONENTS core)
if(TARGET ntrailer::ntrailer)
  message(FATAL_ERROR "COMPONENTS core also imported ntrailer::ntrailer")
endif()
add_executable(consumer_core_only ../core_only.cpp)
target_link_libraries(consumer_core_only PRIVATE ntrailer::core)
