# geometry: shapes, materials, mass properties. No dependency on any other stewie layer.
add_library(stewie_geometry
  mass_properties.cpp
  shapes.cpp
  materials.cpp
  body.cpp)
target_include_directories(stewie_geometry PUBLIC ${STEWIE_ROOT})
target_link_libraries(stewie_geometry PUBLIC Eigen3::Eigen fmt::fmt)
