# firmware: the flight application around control/, its HAL and its backends.
#  - host: the application with the replay HAL (stewie_fw_host) and the simulator's HAL
#    (backends/host/sim_hal.h) built natively
#  - qemu-mps2-an500: the same sources cross-built for the Cortex-M7 (an external project)
#  - teensy41: the board, built with PlatformIO outside CI (backends/teensy41/README.md)
add_library(stewie_firmware_app STATIC
  app/flight_app.cpp
  app/mpu6050.cpp
  app/stewie_params.cpp
  backends/replay/replay_hal.cpp
  backends/host/sim_hal.cpp
  backends/lockstep/lockstep.cpp)
target_include_directories(stewie_firmware_app PUBLIC ${STEWIE_ROOT})
target_compile_options(stewie_firmware_app PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off -fno-math-errno)
target_link_libraries(stewie_firmware_app PUBLIC stewie_control)

add_executable(stewie_fw_host backends/host/replay_main.cpp)
target_compile_options(stewie_fw_host PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(stewie_fw_host PRIVATE stewie_firmware_app)
set_target_properties(stewie_fw_host PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/firmware)

find_program(ARM_GXX arm-none-eabi-g++)
find_program(QEMU_SYSTEM_ARM qemu-system-arm)
find_program(ARM_SIZE arm-none-eabi-size)
if(NOT ARM_GXX OR NOT QEMU_SYSTEM_ARM OR NOT ARM_SIZE)
  message(FATAL_ERROR "the Cortex-M7 build needs gcc-arm-none-eabi and qemu-system-arm (./stewie installs them)")
endif()

include(ExternalProject)
string(REPLACE ";" "|" control_sources "${STEWIE_CONTROL_SOURCES}")
string(REPLACE ";" "|" control_flags "${STEWIE_CONTROL_FLAGS}")
set(STEWIE_M7_BUILD_DIR ${CMAKE_BINARY_DIR}/firmware/m7 CACHE INTERNAL "")
ExternalProject_Add(firmware_m7
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/backends/qemu_mps2_an500
  BINARY_DIR ${STEWIE_M7_BUILD_DIR}
  LIST_SEPARATOR |
  CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/backends/qemu_mps2_an500/toolchain-arm-none-eabi.cmake
             -DCMAKE_BUILD_TYPE=Release -DSTEWIE_ROOT=${STEWIE_ROOT}
             -DSTEWIE_CONTROL_SOURCES=${control_sources} -DSTEWIE_CONTROL_FLAGS=${control_flags}
             -G ${CMAKE_GENERATOR}
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${STEWIE_M7_BUILD_DIR}/stewie_fw_qemu.elf ${STEWIE_M7_BUILD_DIR}/stewie_fw_pil.elf)
set(STEWIE_QEMU_ELF ${STEWIE_M7_BUILD_DIR}/stewie_fw_qemu.elf CACHE INTERNAL "")
set(STEWIE_PIL_ELF ${STEWIE_M7_BUILD_DIR}/stewie_fw_pil.elf CACHE INTERNAL "")

# Test and cost tooling: the deterministic IMU sequence generator.
add_executable(gen_imu_sequence tools/gen_imu_sequence.cpp)
target_link_libraries(gen_imu_sequence PRIVATE stewie_firmware_app)
set_target_properties(gen_imu_sequence PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/firmware)
