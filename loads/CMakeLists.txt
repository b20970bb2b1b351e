# loads: what a case computes on the plant (one Analysis each): reactions, torques, margins.
# loads/loop is its own library, the controller in the loop (above dynamics and firmware); the
# case kinds (statics, vibration, transient, flight) and their shared vocabulary are stewie_loads.

# The controller in the loop: SITL (the firmware's app on the simulator's HAL) and PIL (its
# Cortex-M7 image under QEMU).
add_library(stewie_loop loop/controller_config.cpp loop/sitl.cpp loop/pil.cpp)
target_include_directories(stewie_loop PUBLIC ${STEWIE_ROOT})
target_link_libraries(stewie_loop PUBLIC stewie_dynamics stewie_control fmt::fmt PRIVATE stewie_firmware_app)
# Where the PIL image (firmware/, STEWIE_PIL_ELF) is, relative to the stewie binary's folder
# (the build's top): loads/loop/pil.cpp finds it from the running binary, not from this path.
file(RELATIVE_PATH pil_image_relative ${CMAKE_BINARY_DIR} ${STEWIE_PIL_ELF})
set_source_files_properties(loop/pil.cpp PROPERTIES COMPILE_DEFINITIONS STEWIE_PIL_IMAGE="${pil_image_relative}")

add_library(stewie_loads
  analysis.cpp
  outcome_archive.cpp
  statics/quasi_static.cpp
  statics/clearance_sweep.cpp
  statics/link_loads.cpp
  statics/envelope_kernel.cpp
  statics/envelope_stream.cpp
  statics/envelope.cpp
  statics/envelope_split.cpp
  transient/transient.cpp
  vibration/psd.cpp
  vibration/vibration.cpp
  vibration/flexible_plate.cpp
  vibration/modal.cpp
  vibration/sine_sweep.cpp
  vibration/random_vibration.cpp
  flight/flight_profile.cpp
  flight/altair_profile.cpp
  flight/openrocket_csv.cpp
  flight/flight.cpp
  flight/tuning.cpp
  fe/calculix.cpp
  fe/c3d10.cpp
  fe/craig_bampton.cpp
  fe/convergence.cpp
  fe/part_model.cpp
  fe/fe_result.cpp
  fe/fe_static.cpp
  fe/fe_modal.cpp)
target_include_directories(stewie_loads PUBLIC ${STEWIE_ROOT})
# The firmware only through stewie_loop: no other part of loads/ includes firmware/ (tests/check_layering.py).
target_link_libraries(stewie_loads PUBLIC stewie_dynamics stewie_loop stewie_control fmt::fmt PRIVATE PkgConfig::FFTW3)
find_package(TBB REQUIRED)   # the envelope's sweep across cores (loads/statics/envelope.cpp)
find_package(ZLIB REQUIRED)  # the envelope's gzip results stream
target_link_libraries(stewie_loads PRIVATE TBB::tbb ZLIB::ZLIB)
