#include "studies/study_file.h"

#include <cctype>
#include <filesystem>
#include <fmt/format.h>
#include <set>

#include "studies/case_kind.h"
#include "studies/config.h"
#include "studies/robot_file.h"

namespace stewie::studies {

Study load_study(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  Study study;
  study.file = path;
  study.name = root.string("study", std::filesystem::path(path).stem().string());
  study.description = root.string("description", "");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  study.robot_path = resolve_robot(root.string("robot"), dir.empty() ? "." : dir);
  CaseDefaults defaults;
  defaults.factor_of_safety = root.number_in("factor_of_safety", 1.0, 10.0, kDefaultFactorOfSafety);
  defaults.study_dir = dir.empty() ? "." : dir;

  std::set<std::string> names;
  for (const ConfigNode& c : root.list("cases")) {
    const std::string name = c.string("name");
    const bool safe = !name.empty() && std::isalnum(static_cast<unsigned char>(name[0])) &&
                      name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.") ==
                          std::string::npos;
    if (!safe) c.fail("name", "a case name of letters, digits, '-', '_' and '.', starting with a letter or digit (it names files)");
    if (!names.insert(name).second) c.fail("name", "a case name not used before in this study");
    const std::string type = c.choice("type", case_type_names());
    study.cases.push_back(find_case_kind(type)->read(c, name, defaults));
    c.finish();
  }
  root.finish();
  return study;
}

}  // namespace stewie::studies
