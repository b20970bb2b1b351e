#pragma once
// The case kinds, one per file in this folder; case_kind.cpp lists them.

#include "studies/cases/case_kind.h"

namespace stewie::studies {

const CaseKind& quasi_static_kind();
const CaseKind& clearance_sweep_kind();
const CaseKind& transient_kind();
const CaseKind& modal_kind();
const CaseKind& sine_sweep_kind();
const CaseKind& random_vibration_kind();
const CaseKind& flight_kind();
const CaseKind& tuning_kind();
const CaseKind& envelope_kind();

}  // namespace stewie::studies
