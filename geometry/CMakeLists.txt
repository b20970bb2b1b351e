# geometry: shapes, materials, mass properties, CAD import and export, mesh health, clearance.
# The heavy libraries each stay in their own translation units behind plain headers:
#   OpenCASCADE: step_import.cpp, reference_cad.cpp    assimp: mesh_import.cpp
#   CGAL: mesh_health.cpp, clearance.cpp             Gmsh: tet_mesh.cpp
find_package(OpenCASCADE REQUIRED)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)

add_library(stewie_geometry
  input_file.cpp
  mass_properties.cpp
  section.cpp
  shapes.cpp
  materials.cpp
  body.cpp
  mesh.cpp
  mesh_export.cpp
  mesh_import.cpp
  step_import.cpp
  cad_cache.cpp
  reference_cad.cpp
  mesh_health.cpp
  clearance.cpp
  tet_mesh.cpp)
target_include_directories(stewie_geometry PUBLIC ${STEWIE_ROOT})
target_link_libraries(stewie_geometry PUBLIC Eigen3::Eigen fmt::fmt PRIVATE nlohmann_json::nlohmann_json)

# OpenCASCADE's imported targets carry no include directories (TOOLCHAIN.md).
# As a system directory, so warnings inside its headers are not reported as ours.
set_source_files_properties(step_import.cpp reference_cad.cpp PROPERTIES COMPILE_OPTIONS "-isystem;${OpenCASCADE_INCLUDE_DIR}")
target_link_libraries(stewie_geometry PRIVATE TKXDESTEP TKSTEP TKXCAF TKLCAF TKCAF TKMesh TKBO TKPrim TKTopAlgo
                      TKGeomAlgo TKBRep TKGeomBase TKG3d TKG2d TKMath TKernel TKXSBase)
target_link_libraries(stewie_geometry PRIVATE assimp::assimp CGAL::CGAL)
# Gmsh (libgmsh-dev): its C++ API in tet_mesh.cpp only.
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)  # /usr/include: no include option needed
target_link_libraries(stewie_geometry PRIVATE ${GMSH_LIBRARY})
