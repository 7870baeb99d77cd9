# The Cortex-M4F firmware (preset cortex-m4f, toolchain cmake/toolchains/arm-none-eabi-cortex-m4f):
# two images for QEMU's mps2-an386 with semihosting, over the header-only library:
#   ntrailer_firmware.elf               the closed-loop E2A parking (core headers only)
#   ntrailer_firmware_joint_limits.elf  E2A with joint limits, inside the joint guard (guard/)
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

# The markers, heap accounting and printing both images share.
add_library(ntrailer_firmware_support OBJECT support.cpp startup.c)
target_compile_options(ntrailer_firmware_support PRIVATE -Wall -Wextra -Wpedantic)

foreach(image ntrailer_firmware ntrailer_firmware_joint_limits)
  if(image STREQUAL "ntrailer_firmware")
    add_executable(${image} main.cpp)
  else()
    add_executable(${image} main_joint_limits.cpp)
  endif()
  set_target_properties(${image} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${image} PRIVATE ntrailer_core_mcu ntrailer_firmware_support)
  # GCC's -O3 inlining limits leave scale_command's general path (Eq. 38-40 for the rare
  # overflowing or saturated-beyond-range commands) out of line, and a ScaledCommand returned in
  # memory makes the inlined common path write its result to the stack as well. Higher limits
  # inline it: 22 fewer instructions per step (757 -> 735) for 4.2 KiB of flash, the same code
  # otherwise (the final state is bit for bit the same). docs/performance.md#cortex-m4f.
  target_compile_options(${image} PRIVATE -Wall -Wextra -Wpedantic
                         --param=max-inline-insns-single=1000 --param=max-inline-insns-auto=200)
  target_link_options(${image} PRIVATE
    -nostartfiles --specs=nano.specs --specs=rdimon.specs
    -Wl,--wrap=_sbrk,--wrap=_malloc_r,--wrap=_calloc_r,--wrap=_realloc_r
    -T${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld
    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
  set_target_properties(${image} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld)
  add_custom_command(TARGET ${image} POST_BUILD
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${image}> VERBATIM)
endforeach()
