# dynamics: robot description, kinematics (Eigen only) and the Simbody model (model.cpp is the
# only file here that includes Simbody).
add_library(stewie_dynamics
  robot.cpp
  kinematics.cpp
  model.cpp)
target_include_directories(stewie_dynamics PUBLIC ${STEWIE_ROOT})
target_include_directories(stewie_dynamics PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(stewie_dynamics PUBLIC stewie_geometry PRIVATE ${Simbody_LIBRARIES})
# Debian's Simbody was built without NDEBUG; its clients must be too (see TOOLCHAIN.md).
set_source_files_properties(model.cpp PROPERTIES COMPILE_OPTIONS "-UNDEBUG")
