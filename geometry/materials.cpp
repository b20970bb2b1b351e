#include "geometry/materials.h"

#include <algorithm>
#include <cctype>

#include "geometry/units.h"

namespace stewie::geometry {
using units::gcm3_to_kgm3;
using units::GPa_to_Pa;
using units::MPa_to_Pa;

const std::vector<Material>& materials() {
  // Nominal densities. Polymers vary by grade and print infill: a printed part's real
  // density is set by declaring its mass in the robot file.
  // Elastic constants and strengths are typical room-temperature values; G = E / 2 (1 + nu).
  // Printed and moulded polymers vary with grade, orientation and moisture: they are the
  // least certain numbers here.
  static const std::vector<Material> table = {
      {"ABS", gcm3_to_kgm3(1.04), GPa_to_Pa(2.3), GPa_to_Pa(0.85), MPa_to_Pa(40), MPa_to_Pa(44),
       "generic ABS: 1.02-1.08 g/cm3, E 2.3 GPa, nu 0.35, yield 40 MPa, UTS 44 MPa (MatWeb ABS overview)"},
      {"PLA", gcm3_to_kgm3(1.24), GPa_to_Pa(3.5), GPa_to_Pa(1.29), MPa_to_Pa(60), MPa_to_Pa(65),
       "generic PLA: 1.24 g/cm3, E 3.5 GPa, nu 0.36, yield 60 MPa, UTS 65 MPa (NatureWorks Ingeo 4043D data sheet)"},
      {"PETG", gcm3_to_kgm3(1.27), GPa_to_Pa(2.1), GPa_to_Pa(0.76), MPa_to_Pa(50), MPa_to_Pa(53),
       "generic PETG: 1.27 g/cm3, E 2.1 GPa, nu 0.38, yield 50 MPa, UTS 53 MPa (Eastman Eastar 6763 data sheet)"},
      {"nylon", gcm3_to_kgm3(1.14), GPa_to_Pa(2.7), GPa_to_Pa(0.97), MPa_to_Pa(70), MPa_to_Pa(80),
       "PA6 dry as moulded: 1.14 g/cm3, E 2.7 GPa, nu 0.39, yield 70 MPa, UTS 80 MPa (MatWeb nylon 6 overview)"},
      {"POM", gcm3_to_kgm3(1.41), GPa_to_Pa(3.1), GPa_to_Pa(1.15), MPa_to_Pa(70), MPa_to_Pa(70),
       "acetal homopolymer: 1.41-1.42 g/cm3, E 3.1 GPa, nu 0.35, yield 70 MPa (DuPont Delrin 100 data sheet)"},
      {"steel", gcm3_to_kgm3(7.85), GPa_to_Pa(205), GPa_to_Pa(80), MPa_to_Pa(370), MPa_to_Pa(440),
       "carbon steel AISI 1018 cold drawn: 7.85 g/cm3, E 205 GPa, nu 0.29, yield 370 MPa, UTS 440 MPa (ASM Handbook vol. 1)"},
      {"stainless304", gcm3_to_kgm3(8.00), GPa_to_Pa(193), GPa_to_Pa(75), MPa_to_Pa(215), MPa_to_Pa(505),
       "AISI 304 annealed: 8.00 g/cm3, E 193 GPa, nu 0.29, yield 215 MPa, UTS 505 MPa (ASM Handbook vol. 1)"},
      {"Al6061", gcm3_to_kgm3(2.70), GPa_to_Pa(68.9), GPa_to_Pa(26), MPa_to_Pa(276), MPa_to_Pa(310),
       "aluminium 6061-T6: 2.70 g/cm3, E 68.9 GPa, G 26 GPa, yield 276 MPa, UTS 310 MPa (ASM Handbook vol. 2; MMPDS)"},
      {"Al7075", gcm3_to_kgm3(2.81), GPa_to_Pa(71.7), GPa_to_Pa(26.9), MPa_to_Pa(503), MPa_to_Pa(572),
       "aluminium 7075-T6: 2.81 g/cm3, E 71.7 GPa, G 26.9 GPa, yield 503 MPa, UTS 572 MPa (ASM Handbook vol. 2)"},
      {"Ti6Al4V", gcm3_to_kgm3(4.43), GPa_to_Pa(113.8), GPa_to_Pa(44), MPa_to_Pa(880), MPa_to_Pa(950),
       "titanium Ti-6Al-4V annealed: 4.43 g/cm3, E 113.8 GPa, G 44 GPa, yield 880 MPa, UTS 950 MPa (ASM Handbook vol. 2)"},
      {"brass", gcm3_to_kgm3(8.50), GPa_to_Pa(97), GPa_to_Pa(37), MPa_to_Pa(310), MPa_to_Pa(385),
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
