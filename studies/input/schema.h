#pragma once
// The schema of the robot and study files: every mapping's keys, whether each is required, its
// unit, range, default and meaning. The readers check each mapping against its schema before
// they read it (ConfigNode::expect): every missing required key and every unknown key is
// reported at once, an unknown key with the nearest known one. docs/reference.md is generated
// from these same tables (`stewie reference`, studies/cli/reference_doc.h), and a test fails when the committed file
// differs, so the reference and the parser cannot drift apart. A number key's range and
// default are checked against the reader's own each time it reads one.

#include <limits>
#include <string>
#include <vector>

namespace stewie::studies {

struct KeySpec {
  std::string key;
  bool required = false;
  std::string type;     ///< "number", "[x, y, z]", "string", "mapping", "list of mappings", "true | false" ...
  std::string unit;     ///< the unit of the value as written ("mm", "deg", "kg-cm"), "" when none
  std::string range;    ///< allowed values, when more than the type says
  std::string def;      ///< the default, as the file would write it ("" when required or none)
  std::string meaning;
  // A number's limits and default: ConfigNode checks the reader's against them.
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  double def_value = std::numeric_limits<double>::quiet_NaN();
};

/// A number from lo to hi, required.
KeySpec required_number(std::string key, std::string unit, double lo, double hi, std::string meaning);
/// A number from lo to hi, default def.
KeySpec number(std::string key, std::string unit, double lo, double hi, double def, std::string meaning);
/// A whole number from lo to hi (ConfigNode::integer_in refuses 2.5).
KeySpec integer(std::string key, double lo, double hi, double def, std::string meaning);
/// A number from lo to hi whose default is computed (described in def_text).
KeySpec number_computed(std::string key, std::string unit, double lo, double hi, std::string def_text, std::string meaning);
/// Anything else.
KeySpec required_key(std::string key, std::string type, std::string unit, std::string meaning);
KeySpec optional_key(std::string key, std::string type, std::string unit, std::string def, std::string meaning);

struct MapSpec {
  std::string name;   ///< where it sits, as a key path: "layout", "cases[] (type: flight).profile"
  std::string intro;  ///< what the mapping is, one or two sentences
  std::vector<KeySpec> keys;
  const KeySpec* find(const std::string& key) const;
};

/// The nearest of `known` to `key`, or "" when none is near (an edit distance of at most a
/// third of the key's length, or the same key with another unit suffix: crank_length_m for
/// crank_length_mm).
std::string nearest_key(const std::string& key, const std::vector<std::string>& known);


}  // namespace stewie::studies
