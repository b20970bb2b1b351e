# The Cortex-M7 build of the flight application for QEMU's mps2-an500. A project of its own,
# configured with toolchain-arm-none-eabi.cmake by firmware/CMakeLists.txt.
cmake_minimum_required(VERSION 3.25)
project(stewie_firmware_m7 LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS ON)  # gnu++17, as Teensy's core builds

if(NOT STEWIE_ROOT OR NOT STEWIE_CONTROL_SOURCES)
  message(FATAL_ERROR "configure through the top-level stewie build")
endif()
string(REPLACE "|" ";" control_sources "${STEWIE_CONTROL_SOURCES}")
string(REPLACE "|" ";" control_flags "${STEWIE_CONTROL_FLAGS}")

set(CMAKE_C_FLAGS_RELEASE "-O2")
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
set(common_flags -Wall -Wextra -ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno
    $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>)

# control/ alone, freestanding: linked with -nostdlib below to prove it needs no C or C++ library.
add_library(control_m7 STATIC ${control_sources})
target_include_directories(control_m7 PUBLIC ${STEWIE_ROOT})
target_compile_options(control_m7 PRIVATE ${common_flags} ${control_flags})

add_executable(control_freestanding_m7.elf ${STEWIE_ROOT}/tests/control/freestanding_link_check.cpp)
target_compile_options(control_freestanding_m7.elf PRIVATE ${common_flags} ${control_flags})
target_link_libraries(control_freestanding_m7.elf PRIVATE control_m7)
target_link_options(control_freestanding_m7.elf PRIVATE -nostdlib -nostartfiles -Wl,--gc-sections -Wl,-e,freestanding_entry
                    -Wl,--no-undefined)

add_executable(stewie_fw_qemu.elf
  startup.c
  main.cpp
  ${STEWIE_ROOT}/firmware/app/flight_app.cpp
  ${STEWIE_ROOT}/firmware/app/mpu6050.cpp
  ${STEWIE_ROOT}/firmware/app/stewie_params.cpp
  ${STEWIE_ROOT}/firmware/backends/replay/replay_hal.cpp)
target_compile_options(stewie_fw_qemu.elf PRIVATE ${common_flags})
target_link_libraries(stewie_fw_qemu.elf PRIVATE control_m7)
target_link_options(stewie_fw_qemu.elf PRIVATE -nostartfiles -T ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld
                    --specs=nano.specs --specs=rdimon.specs -u _printf_float -Wl,--gc-sections
                    -Wl,-Map=stewie_fw_qemu.map)
target_link_libraries(stewie_fw_qemu.elf PRIVATE m)

# Processor in the loop: the lockstep target on the same start-up, driven by the simulator
# through semihosting pipes (loads/loop/pil.cpp).
add_executable(stewie_fw_pil.elf
  startup.c
  pil_main.cpp
  ${STEWIE_ROOT}/firmware/backends/lockstep/lockstep.cpp
  ${STEWIE_ROOT}/firmware/backends/host/sim_hal.cpp
  ${STEWIE_ROOT}/firmware/app/flight_app.cpp
  ${STEWIE_ROOT}/firmware/app/mpu6050.cpp)
target_compile_options(stewie_fw_pil.elf PRIVATE ${common_flags})
target_link_libraries(stewie_fw_pil.elf PRIVATE control_m7)
target_link_options(stewie_fw_pil.elf PRIVATE -nostartfiles -T ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld
                    --specs=nano.specs --specs=rdimon.specs -Wl,--gc-sections -Wl,-Map=stewie_fw_pil.map)
target_link_libraries(stewie_fw_pil.elf PRIVATE m)
