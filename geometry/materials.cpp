#include "geometry/materials.h"

#include <algorithm>
#include <cctype>

namespace stewie::geometry {

const std::vector<Material>& materials() {
  // Nominal densities. Polymers vary by grade and print infill: a printed part's real
  // density is set by declaring its mass in the robot file.
  // Elastic constants and strengths are typical room-temperature values; G = E / 2 (1 + nu).
  // Printed and moulded polymers vary with grade, orientation and moisture: they are the
  // least certain numbers here.
  static const std::vector<Material> table = {
      {"ABS", 1040.0, 2.3e9, 0.85e9, 40e6, 44e6,
       "generic ABS: 1.02-1.08 g/cm3, E 2.3 GPa, nu 0.35, yield 40 MPa, UTS 44 MPa (MatWeb ABS overview)"},
      {"PLA", 1240.0, 3.5e9, 1.29e9, 60e6, 65e6,
       "generic PLA: 1.24 g/cm3, E 3.5 GPa, nu 0.36, yield 60 MPa, UTS 65 MPa (NatureWorks Ingeo 4043D data sheet)"},
      {"PETG", 1270.0, 2.1e9, 0.76e9, 50e6, 53e6,
       "generic PETG: 1.27 g/cm3, E 2.1 GPa, nu 0.38, yield 50 MPa, UTS 53 MPa (Eastman Eastar 6763 data sheet)"},
      {"nylon", 1140.0, 2.7e9, 0.97e9, 70e6, 80e6,
       "PA6 dry as moulded: 1.14 g/cm3, E 2.7 GPa, nu 0.39, yield 70 MPa, UTS 80 MPa (MatWeb nylon 6 overview)"},
      {"POM", 1410.0, 3.1e9, 1.15e9, 70e6, 70e6,
       "acetal homopolymer: 1.41-1.42 g/cm3, E 3.1 GPa, nu 0.35, yield 70 MPa (DuPont Delrin 100 data sheet)"},
      {"steel", 7850.0, 205e9, 80e9, 370e6, 440e6,
       "carbon steel AISI 1018 cold drawn: 7.85 g/cm3, E 205 GPa, nu 0.29, yield 370 MPa, UTS 440 MPa (ASM Handbook vol. 1)"},
      {"stainless304", 8000.0, 193e9, 75e9, 215e6, 505e6,
       "AISI 304 annealed: 8.00 g/cm3, E 193 GPa, nu 0.29, yield 215 MPa, UTS 505 MPa (ASM Handbook vol. 1)"},
      {"Al6061", 2700.0, 68.9e9, 26e9, 276e6, 310e6,
       "aluminium 6061-T6: 2.70 g/cm3, E 68.9 GPa, G 26 GPa, yield 276 MPa, UTS 310 MPa (ASM Handbook vol. 2; MMPDS)"},
      {"Al7075", 2810.0, 71.7e9, 26.9e9, 503e6, 572e6,
       "aluminium 7075-T6: 2.81 g/cm3, E 71.7 GPa, G 26.9 GPa, yield 503 MPa, UTS 572 MPa (ASM Handbook vol. 2)"},
      {"Ti6Al4V", 4430.0, 113.8e9, 44e9, 880e6, 950e6,
       "titanium Ti-6Al-4V annealed: 4.43 g/cm3, E 113.8 GPa, G 44 GPa, yield 880 MPa, UTS 950 MPa (ASM Handbook vol. 2)"},
      {"brass", 8500.0, 97e9, 37e9, 310e6, 385e6,
       "C36000 free-cutting brass, half hard: 8.50 g/cm3, E 97 GPa, G 37 GPa, yield 310 MPa, UTS 385 MPa (CDA data)"},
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
