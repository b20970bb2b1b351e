# dynamics: the robot description and its plants. Simbody lives only in simbody_model.cpp and
# simbody_linearize.cpp (with their internal header simbody_system.h),
# CVODE only in fast_simulator.cpp, KINSOL only in equilibrium.cpp; everything else is Eigen.
find_package(SUNDIALS REQUIRED)

add_library(stewie_dynamics
  robot.cpp
  robot_builder.cpp
  kinematics.cpp
  servo_model.cpp
  imu_model.cpp
  base_motion.cpp
  reactions.cpp
  reduced_model.cpp
  simulator.cpp
  simbody_model.cpp
  simbody_linearize.cpp
  fast_simulator.cpp
  equilibrium.cpp
  plant.cpp
  mjcf_export.cpp)
target_include_directories(stewie_dynamics PUBLIC ${STEWIE_ROOT})
target_include_directories(stewie_dynamics SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
# SUNDIALS is linked statically and ahead of Simbody: Debian's libSimTKmath exports its own,
# older copies of SUNDIALS' N_Vector functions (N_VNew_Serial, ...) for its CPodes integrator.
# Against the shared SUNDIALS the dynamic linker binds our calls to Simbody's copies, whose
# structures differ, and SUNLinSol_Dense rejects the vector. Bound statically, our calls never
# reach Simbody's symbols, and Simbody's own calls stay inside libSimTKmath.
target_link_libraries(stewie_dynamics PUBLIC stewie_geometry
                      PRIVATE SUNDIALS::cvode_static SUNDIALS::kinsol_static SUNDIALS::nvecserial_static
                              SUNDIALS::sunmatrixdense_static SUNDIALS::sunlinsoldense_static SUNDIALS::generic_static
                              ${Simbody_LIBRARIES})
# Debian's Simbody was built without NDEBUG; its clients must be too (see TOOLCHAIN.md).
set_source_files_properties(simbody_model.cpp simbody_linearize.cpp PROPERTIES COMPILE_OPTIONS "-UNDEBUG")
# The fast paths (Eigen only, no Simbody headers) run without Eigen's per-element range checks:
# they cost half the time of the fast plant's right-hand side. Everything else keeps them.
set_source_files_properties(kinematics.cpp reactions.cpp reduced_model.cpp fast_simulator.cpp servo_model.cpp
                            PROPERTIES COMPILE_DEFINITIONS EIGEN_NO_DEBUG)
