cmake_minimum_required(VERSION 3.25)
project(stewie VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Debian's Simbody is built without NDEBUG; a client built with NDEBUG has a different class
# layout and crashes in realizeTopology. We keep assertions on everywhere (no -DNDEBUG in any
# configuration), which also keeps Eigen's and our own invariant checks alive.
foreach(cfg RELEASE RELWITHDEBINFO MINSIZEREL)
  string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_${cfg} "${CMAKE_CXX_FLAGS_${cfg}}")
  string(REPLACE "-DNDEBUG" "" CMAKE_C_FLAGS_${cfg} "${CMAKE_C_FLAGS_${cfg}}")
endforeach()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Simbody REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET GLOBAL fftw3)  # PSD synthesis (loads/vibration/psd.cpp)

# Every target includes from the project root: #include "dynamics/kinematics.h".
set(STEWIE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

enable_testing()

# One library per layer; each depends only on the layers below it.
add_subdirectory(control)    # freestanding flight controller (host build)
add_subdirectory(geometry)   # shapes, materials, mass properties
add_subdirectory(dynamics)   # robot description, kinematics, Simbody model
add_subdirectory(firmware)   # flight application; Cortex-M7 build run under QEMU
add_subdirectory(loads)      # load cases -> joint reactions, margins; loads/loop: SITL and PIL
add_subdirectory(studies)    # study and robot files, reports, the stewie CLI
add_subdirectory(tests)
