#pragma once
// `stewie init robot FILE` and `stewie init study FILE [--robot R]`: commented starter files
// (studies/templates/) that run as they are.

#include <string>

namespace stewie::studies {

/// Writes the starter `kind` ("robot" or "study") to `file`, never over an existing file. A
/// study names `robot` (as written in its robot: key). Throws InputError; returns the exit code.
int write_starter_file(const std::string& kind, const std::string& file, const std::string& robot = "stewie");

/// The template's text (what write_starter_file writes).
std::string starter_text(const std::string& kind, const std::string& robot = "stewie");

}  // namespace stewie::studies
