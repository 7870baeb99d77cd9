# A minimal user project: finds the installed ntrailer and runs a closed loop with it.
cmake_minimum_required(VERSION 3.18)
project(ntrailer_consumer LANGUAGES CXX)
find_package(ntrailer 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ntrailer::ntrailer)
add_executable(consumer_core core_only.cpp)
target_link_libraries(consumer_core PRIVATE ntrailer::core)
