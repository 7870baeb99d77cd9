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
  target_compile_options(${image} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_options(${image} PRIVATE
    -nostartfiles --specs=nano.specs --specs=rdimon.specs
    -Wl,--wrap=_sbrk,--wrap=_malloc_r,--wrap=_calloc_r,--wrap=_realloc_r
    -T${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld
    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
  set_target_properties(${image} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld)
  add_custom_command(TARGET ${image} POST_BUILD
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${image}> VERBATIM)
endforeach()
