# Cortex-M4F (ARMv7E-M, single-precision FPU, hard float) with Debian's arm-none-eabi GCC and
# newlib. Bare metal: no exceptions, no RTTI, no heap (firmware/ links its own startup file and
# linker script). No FMA contraction (-ffp-contract=off), so that float results compare with the
# host build's operation for operation. Used by the preset `cortex-m4f` and by the firmware test.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
# Try-compiles cannot link without the firmware's startup file and linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(NTRAILER_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${NTRAILER_MCU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${NTRAILER_MCU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti \
-fno-threadsafe-statics -fno-math-errno -ffp-contract=off")
set(CMAKE_ASM_FLAGS_INIT "${NTRAILER_MCU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${NTRAILER_MCU_FLAGS} -Wl,--gc-sections")

# Headers (Eigen) come from the host's /usr/include/eigen3; libraries and programs from the
# cross toolchain only.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
