#include "studies/cli/starter_files.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "studies/input/config.h"

namespace stewie::studies {

std::string starter_text(const std::string& kind, const std::string& robot) {
  const std::string path = std::string(STEWIE_SOURCE_DIR) + "/studies/templates/" + kind + ".yaml";
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("no starter file for '{}' ({} cannot be read)", kind, path));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string placeholder = "robot: ROBOT";
  if (const auto at = text.find(placeholder); at != std::string::npos) text.replace(at, placeholder.size(), "robot: " + robot);
  return text;
}

int write_starter_file(const std::string& kind, const std::string& file, const std::string& robot) {
  namespace fs = std::filesystem;
  if (fs::exists(file)) throw InputError(fmt::format("{}: the file exists; it is not overwritten", file));
  const std::string text = starter_text(kind, robot);
  const std::string tmp = file + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f || std::fputs(text.c_str(), f) < 0 || std::fclose(f) != 0 || std::rename(tmp.c_str(), file.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(fmt::format("{}: cannot write the file", file));
  }
  fmt::print("wrote {}; {}\n", file,
             kind == "robot" ? fmt::format("check it with: stewie describe --robot {}", file)
                             : fmt::format("run it with: stewie run {}", file));
  return 0;
}

}  // namespace stewie::studies
