# loads: load cases evaluated on the model: reactions, torques, margins.
add_library(stewie_loads quasi_static.cpp clearance_sweep.cpp)
target_include_directories(stewie_loads PUBLIC ${STEWIE_ROOT})
target_link_libraries(stewie_loads PUBLIC stewie_dynamics fmt::fmt)
