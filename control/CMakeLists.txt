# control: the flight controller, freestanding C++17 (no heap, exceptions, RTTI or iostreams).
# The same sources build here for the host and in firmware/ for the Cortex-M7.
set(STEWIE_CONTROL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/fmath.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/estimator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/attitude_filter.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pid.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/servo_output.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/flight_controller.cpp
  CACHE INTERNAL "control/ sources, shared with the firmware build")
# Flags that make the controller freestanding and its floating point reproducible on both
# targets: no FMA contraction, no errno from sqrt (so it is one instruction).
set(STEWIE_CONTROL_FLAGS -ffreestanding -fno-exceptions -fno-rtti -fno-threadsafe-statics
    -ffp-contract=off -fno-math-errno CACHE INTERNAL "")

add_library(stewie_control STATIC ${STEWIE_CONTROL_SOURCES})
target_include_directories(stewie_control PUBLIC ${STEWIE_ROOT})
target_compile_options(stewie_control PRIVATE ${STEWIE_CONTROL_FLAGS})
