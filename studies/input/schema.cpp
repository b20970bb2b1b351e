#include "studies/input/schema.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>


namespace stewie::studies {
namespace {

std::string number_text(double v) { return fmt::format("{:g}", v); }

std::string range_text(double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi)) return "";
  return fmt::format("{} to {}", number_text(lo), number_text(hi));
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// "crank_length_mm" -> "crank_length": the key without its unit suffix.
std::string stem(const std::string& key) {
  const std::size_t u = key.rfind('_');
  return u == std::string::npos ? key : key.substr(0, u);
}

}  // namespace

KeySpec required_number(std::string key, std::string unit, double lo, double hi, std::string meaning) {
  KeySpec k{std::move(key), true, "number", std::move(unit), range_text(lo, hi), "", std::move(meaning)};
  k.lo = lo;
  k.hi = hi;
  return k;
}

KeySpec number(std::string key, std::string unit, double lo, double hi, double def, std::string meaning) {
  KeySpec k{std::move(key), false, "number", std::move(unit), range_text(lo, hi), number_text(def), std::move(meaning)};
  k.lo = lo;
  k.hi = hi;
  k.def_value = def;
  return k;
}

KeySpec integer(std::string key, double lo, double hi, double def, std::string meaning) {
  KeySpec k = number(std::move(key), "", lo, hi, def, std::move(meaning));
  k.type = "whole number";
  return k;
}

KeySpec number_computed(std::string key, std::string unit, double lo, double hi, std::string def_text, std::string meaning) {
  KeySpec k{std::move(key), false, "number", std::move(unit), range_text(lo, hi), std::move(def_text), std::move(meaning)};
  k.lo = lo;
  k.hi = hi;
  return k;
}

KeySpec required_key(std::string key, std::string type, std::string unit, std::string meaning) {
  return KeySpec{std::move(key), true, std::move(type), std::move(unit), "", "", std::move(meaning)};
}

KeySpec optional_key(std::string key, std::string type, std::string unit, std::string def, std::string meaning) {
  return KeySpec{std::move(key), false, std::move(type), std::move(unit), "", std::move(def), std::move(meaning)};
}

const KeySpec* MapSpec::find(const std::string& key) const {
  for (const KeySpec& k : keys)
    if (k.key == key) return &k;
  return nullptr;
}

std::string nearest_key(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = key.size() / 3 + 1;
  for (const std::string& k : known) {
    if (k == key) continue;
    if (stem(k) == stem(key) && k.find('_') != std::string::npos) return k;  // another unit suffix
    const std::size_t d = edit_distance(key, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

}  // namespace stewie::studies
