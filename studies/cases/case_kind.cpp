#include "studies/cases/case_kind.h"

#include "studies/cases/kinds.h"

namespace stewie::studies {

const std::vector<const CaseKind*>& case_kinds() {
  // The one list of case types: reports show them in this order.
  static const std::vector<const CaseKind*> kinds = {&quasi_static_kind(), &clearance_sweep_kind(), &transient_kind(),
                                                      &modal_kind(),        &sine_sweep_kind(),      &random_vibration_kind(),
                                                      &flight_kind(),         &tuning_kind(),          &envelope_kind()};
  return kinds;
}

const CaseKind* find_case_kind(const std::string& type) {
  for (const CaseKind* k : case_kinds())
    if (type == k->type()) return k;
  return nullptr;
}

std::vector<std::string> case_type_names() {
  std::vector<std::string> out;
  for (const CaseKind* k : case_kinds()) out.push_back(k->type());
  return out;
}

}  // namespace stewie::studies
