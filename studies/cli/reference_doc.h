#pragma once
// `stewie reference`: the robot and study file reference (docs/reference.md), generated from the
// schemas the readers check (studies/input/schema.h), so that the two cannot drift apart.

#include <string>

namespace stewie::studies {

/// docs/reference.md: the robot file's mappings, the study file's, and each case type's.
std::string reference_markdown();

}  // namespace stewie::studies
