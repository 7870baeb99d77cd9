# The Cortex-M4F firmware (preset cortex-m4f, toolchain cmake/toolchains/arm-none-eabi-cortex-m4f):
# the closed-loop E2A parking over the header-only core, for QEMU's mps2-an386 with semihosting.
#   cmake --preset cortex-m4f && cmake --build --preset cortex-m4f
#   timeout 60 qemu-system-arm -M mps2-an386 -nographic -semihosting -kernel \
#     build/cortex-m4f/firmware/ntrailer_firmware.elf
enable_language(C)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(ntrailer_core_mcu INTERFACE)
target_include_directories(ntrailer_core_mcu INTERFACE ${PROJECT_SOURCE_DIR}/include)
# Eigen's headers only; no alignment assumptions beyond the core's, no run-time allocation.
target_include_directories(ntrailer_core_mcu SYSTEM INTERFACE ${EIGEN3_INCLUDE_DIRS})
target_compile_definitions(ntrailer_core_mcu INTERFACE EIGEN_NO_DEBUG)
target_compile_features(ntrailer_core_mcu INTERFACE cxx_std_17)

add_executable(ntrailer_firmware main.cpp startup.c)
set_target_properties(ntrailer_firmware PROPERTIES SUFFIX ".elf")
target_link_libraries(ntrailer_firmware PRIVATE ntrailer_core_mcu)
target_compile_options(ntrailer_firmware PRIVATE -Wall -Wextra -Wpedantic)
target_link_options(ntrailer_firmware PRIVATE
  -nostartfiles --specs=nano.specs --specs=rdimon.specs
  -Wl,--wrap=_sbrk,--wrap=_malloc_r,--wrap=_calloc_r,--wrap=_realloc_r
  -T${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/ntrailer_firmware.map)
set_target_properties(ntrailer_firmware PROPERTIES LINK_DEPENDS
                      ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld)
add_custom_command(TARGET ntrailer_firmware POST_BUILD
  COMMAND ${CMAKE_SIZE} $<TARGET_FILE:ntrailer_firmware> VERBATIM)
