#include "geometry/materials.h"

#include <algorithm>
#include <cctype>

namespace stewie::geometry {

const std::vector<Material>& materials() {
  // Nominal densities. Polymers vary by grade and print infill: a printed part's real
  // density is set by declaring its mass in the robot file.
  static const std::vector<Material> table = {
      {"ABS", 1040.0, "generic ABS, 1.02-1.08 g/cm3 (MatWeb ABS overview)"},
      {"PLA", 1240.0, "generic PLA, 1.24 g/cm3 (NatureWorks Ingeo 4043D data sheet)"},
      {"PETG", 1270.0, "generic PETG, 1.27 g/cm3 (Eastman Eastar 6763 data sheet)"},
      {"nylon", 1140.0, "PA6 / PA66, 1.14 g/cm3 (MatWeb nylon 6 overview)"},
      {"POM", 1410.0, "acetal homopolymer, 1.41-1.42 g/cm3 (DuPont Delrin 100 data sheet)"},
      {"steel", 7850.0, "carbon steel, 7.85 g/cm3 (ASM Handbook vol. 1)"},
      {"stainless304", 8000.0, "AISI 304, 8.00 g/cm3 (ASM Handbook vol. 1)"},
      {"Al6061", 2700.0, "aluminium 6061-T6, 2.70 g/cm3 (ASM Handbook vol. 2)"},
      {"Al7075", 2810.0, "aluminium 7075-T6, 2.81 g/cm3 (ASM Handbook vol. 2)"},
      {"Ti6Al4V", 4430.0, "titanium Ti-6Al-4V, 4.43 g/cm3 (ASM Handbook vol. 2)"},
      {"brass", 8500.0, "C36000 free-cutting brass, 8.50 g/cm3 (CDA data)"},
  };
  return table;
}

std::optional<Material> find_material(const std::string& name) {
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
  };
  for (const auto& m : materials()) {
    if (lower(m.name) == lower(name)) return m;
  }
  return std::nullopt;
}

std::string material_names() {
  std::string names;
  for (const auto& m : materials()) names += (names.empty() ? "" : ", ") + m.name;
  return names;
}

}  // namespace stewie::geometry
