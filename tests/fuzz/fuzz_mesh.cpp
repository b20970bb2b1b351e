// Fuzzes the mesh reader (assimp behind geometry::read_mesh_file): any bytes as a mesh file with
// the extension in STEWIE_FUZZ_MESH_EXT (.stl, .obj, .ply or .off; default .stl), since assimp
// picks its importer by the extension. read_mesh_file documents CadError for a file it cannot
// read; any other exception, a crash, a hang, a leak or a sanitizer report is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "geometry/cad_import.h"
#include "tests/fuzz/fuzz_support.h"

namespace {
std::string extension() {
  const char* e = std::getenv("STEWIE_FUZZ_MESH_EXT");
  const std::string ext = e && *e ? e : ".stl";
  if (ext != ".stl" && ext != ".obj" && ext != ".ply" && ext != ".off") {
    std::fprintf(stderr, "fuzz_mesh: STEWIE_FUZZ_MESH_EXT=%s: expected .stl, .obj, .ply or .off\n", ext.c_str());
    std::exit(2);
  }
  return ext;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string name = "mesh" + extension();
  const std::string path = stewie::fuzz::write_input(data, size, name);
  try {
    (void)stewie::geometry::read_mesh_file(path, stewie::geometry::LengthUnit::kMillimetre);
  } catch (const stewie::geometry::CadError&) {
    // a file that cannot be read, reported as the reader documents
  }
  return 0;
}
