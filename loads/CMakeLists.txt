# loads: case types evaluated on the plant (one Analysis each): reactions, torques, margins.
add_library(stewie_loads analysis.cpp quasi_static.cpp clearance_sweep.cpp transient.cpp psd.cpp vibration.cpp modal.cpp sine_sweep.cpp random_vibration.cpp
  flight_profile.cpp altair_profile.cpp openrocket_csv.cpp
  controller_config.cpp sitl.cpp pil.cpp flight.cpp tuning.cpp
  link_loads.cpp envelope.cpp outcome_archive.cpp)
target_include_directories(stewie_loads PUBLIC ${STEWIE_ROOT})
target_link_libraries(stewie_loads PUBLIC stewie_dynamics stewie_control fmt::fmt PRIVATE stewie_firmware_app PkgConfig::FFTW3)
find_package(TBB REQUIRED)   # the envelope's sweep across cores (loads/envelope.cpp)
find_package(ZLIB REQUIRED)  # the envelope's gzip results stream
target_link_libraries(stewie_loads PRIVATE TBB::tbb ZLIB::ZLIB)
# Processor in the loop: the Cortex-M7 image the firmware/ build makes (loads/pil.cpp).
set_source_files_properties(pil.cpp PROPERTIES COMPILE_DEFINITIONS
                            STEWIE_PIL_ELF="${CMAKE_BINARY_DIR}/firmware/m7/stewie_fw_pil.elf")
