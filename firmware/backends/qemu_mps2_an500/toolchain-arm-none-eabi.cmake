# Cross toolchain for the Cortex-M7 (Debian's gcc-arm-none-eabi).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
# Teensy 4.1's own core uses the same CPU flags.
set(STEWIE_M7_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${STEWIE_M7_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${STEWIE_M7_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${STEWIE_M7_FLAGS}")
