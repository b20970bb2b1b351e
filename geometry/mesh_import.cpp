// The assimp translation unit: mesh files to triangle meshes.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "geometry/input_file.h"
#include "geometry/cad_import.h"
#include "geometry/units.h"

namespace stewie::geometry {
namespace {
std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// STL stores every triangle's corners separately, and assimp splits OBJ and PLY vertices per
// face corner: connectivity is read by merging corners at exactly the same position. The count
// is reported with the part (CadPart::merged_vertices).
int merge_exact_positions(TriangleMesh* m) {
  std::map<std::array<double, 3>, int> index;
  std::vector<Eigen::Vector3d> unique;
  std::vector<int> id(m->vertices.size());
  for (std::size_t i = 0; i < m->vertices.size(); ++i) {
    const auto& v = m->vertices[i];
    const auto [it, inserted] = index.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(unique.size()));
    if (inserted) unique.push_back(v);
    id[i] = it->second;
  }
  for (auto& t : m->triangles)
    for (int& k : t) k = id[k];
  const int merged = static_cast<int>(m->vertices.size() - unique.size());
  m->vertices = std::move(unique);
  return merged;
}

// ---------------------------------------------------------------------------------------------
// Checks before assimp sees a file. assimp trusts a header's counts and allocates for them before
// it reads a single vertex: a 300-byte OFF declaring millions of vertices takes gigabytes and a
// minute. Each format's counts are checked against the fewest bytes an element can take: an
// ASCII number and its separator are at least 2 bytes, a binary element the sum of its
// properties' sizes. The same pass refuses the malformed structures that crash, hang or abort
// assimp 5.2.5 (found by fuzzing, docs/fuzzing.md; the inputs are in tests/fuzz/findings/).

using Count = std::uint64_t;
constexpr Count kHuge = std::numeric_limits<Count>::max();

Count saturating_mul(Count a, Count b) { return (b != 0 && a > kHuge / b) ? kHuge : a * b; }
Count saturating_add(Count a, Count b) { return a > kHuge - b ? kHuge : a + b; }

// A reader over the file that knows its offset: a header is read a byte at a time, the data
// after it (when it must be checked too) at once.
class ByteReader {
 public:
  explicit ByteReader(const std::string& path) : in_(path, std::ios::binary) {}
  bool ok() const { return static_cast<bool>(in_); }
  int get() {
    const int c = in_.get();
    if (c != std::char_traits<char>::eof()) ++offset_;
    return c;
  }
  Count offset() const { return offset_; }
  std::string rest() {
    std::string s((std::istreambuf_iterator<char>(in_)), std::istreambuf_iterator<char>());
    offset_ += s.size();
    return s;
  }

 private:
  std::ifstream in_;
  Count offset_ = 0;
};

// A header's text for a message: at most `n` characters, anything unprintable as '?'.
std::string printable(const std::string& s, std::size_t n) {
  std::string out = s.substr(0, n);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return s.size() > n ? out + "..." : out;
}

bool is_space(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// The leading digits of a word, saturated; nullopt when it does not start with one.
std::optional<Count> leading_count(const std::string& t) {
  if (t.empty() || !std::isdigit(static_cast<unsigned char>(t[0]))) return std::nullopt;
  Count n = 0;
  for (const char c : t) {
    if (!std::isdigit(static_cast<unsigned char>(c))) break;
    n = saturating_add(saturating_mul(n, 10), static_cast<Count>(c - '0'));
  }
  return n;
}

// OFF: "[ST][C][N][4][n]OFF [dim] nv nf ne", or the counts alone, with '#' comment lines, read
// exactly as assimp's OFF reader reads them (so the counts checked are the counts it would use).
struct OffHeader {
  Count vertices = 0, faces = 0;
  Count data_offset = 0;        // first byte after the counts
  Count min_vertex_bytes = 6;   // three coordinates and their separators (plus optional fields)
  bool dimension_wrapped = false;  // the nOFF dimension is past 2^32
  uint32_t dimension_as_read = 0;  // what assimp's 32-bit reader makes of it
};

// Returns false when the header is not one assimp reads (it then reports the file itself).
bool parse_off_header(const std::string& buf, OffHeader* h) {
  const char* const begin = buf.c_str();  // NUL-terminated, as assimp's buffer is
  const char* const end = begin + buf.size();
  const char* car = begin;
  auto skip_space_and_line_end = [&] {
    while (*car == ' ' || *car == '\t' || *car == '\r' || *car == '\n') ++car;
  };
  auto skip_line = [&] {
    while (*car != '\r' && *car != '\n' && *car != '\0') ++car;
    while (*car == '\r' || *car == '\n') ++car;
  };
  auto next_token = [&] {
    skip_space_and_line_end();
    while (car < end && (*car == '#' || *car == '\n' || *car == '\r')) {
      skip_line();
      skip_space_and_line_end();
    }
  };
  // Leading digits, saturated; `wrapped` gets the value assimp's 32-bit strtoul10 takes from
  // them. A count past 2^32 is refused by the size check (saturated, it cannot fit), never
  // taken as the small number assimp would wrap it to.
  uint32_t wrapped = 0;
  auto number = [&] {
    Count n = 0;
    wrapped = 0;
    while (*car >= '0' && *car <= '9') {
      wrapped = wrapped * 10u + static_cast<uint32_t>(*car - '0');
      n = saturating_add(saturating_mul(n, 10), static_cast<Count>(*car++ - '0'));
    }
    return n;
  };
  next_token();
  Count extra = 0;
  auto left = [&] { return end - car; };  // assimp's "car < end - k" is "left() > k"
  if (left() > 2 && car[0] == 'S' && car[1] == 'T') car += 2, extra += 4;  // texture coordinates
  if (left() > 1 && car[0] == 'C') ++car, extra += 2;                       // a colour (1 to 4 numbers)
  if (left() > 1 && car[0] == 'N') ++car, extra += 6;                       // a normal
  bool homogeneous = false, has_dimension = false;
  if (left() > 1 && car[0] == '4') ++car, homogeneous = true;
  if (left() > 1 && car[0] == 'n') ++car, has_dimension = true;
  Count dims = 3;
  if (left() > 3 && car[0] == 'O' && car[1] == 'F' && car[2] == 'F') {
    car += 3;
    next_token();
  } else {
    homogeneous = false;
    next_token();
    if (left() <= 1 || *car < '0' || *car > '9') return false;
  }
  if (has_dimension) {
    dims = number();
    next_token();
  }
  if (dims > 0xFFFFFFFFu) {
    // assimp would wrap it (8888888 and 98 zeros is 0 modulo 2^32) and take the numbers after
    // it for the counts: refused here, whatever they are.
    h->dimension_wrapped = true;
    h->dimension_as_read = wrapped;
    return true;
  }
  if (dims > 3) return false;  // assimp refuses it itself
  next_token();
  h->vertices = number();
  next_token();
  h->faces = number();
  next_token();
  number();  // the edge count
  next_token();
  if (h->vertices == 0 || h->faces == 0) return false;
  h->data_offset = static_cast<Count>(car - begin);
  h->min_vertex_bytes = 2 * std::max<Count>(dims, 1) + (homogeneous ? 2 : 0) + extra;
  return true;
}

// The lines assimp's OFF reader takes after the header, checked as it will read them: it skips a
// face line whose corner count is 0 or above 9, and its two passes over the faces then disagree
// (assimp 5.2.5): a file whose faces are all skipped crashes it, and so does one with a skipped
// face before a good one (a fuzz finding, tests/fuzz/findings/assimp-off-skipped-face-segv.off),
// so any such face is refused; a line over 4095 characters overflows its line buffer; a corner
// past the vertices it takes for the last vertex.
void check_off_body(const std::string& path, const std::string& buf, const OffHeader& h) {
  const char* p = buf.c_str() + h.data_offset;
  auto line_end = [](char c) { return c == '\r' || c == '\n' || c == '\0' || c == '\f'; };
  Count number = 0;
  auto next_line = [&](const char** begin, std::size_t* length) {
    if (*p == '\0') return false;
    *begin = p;
    while (!line_end(*p)) ++p;
    *length = static_cast<std::size_t>(p - *begin);
    while (*p != '\0' && line_end(*p)) ++p;
    ++number;
    if (*length > 4095) {
      throw CadError(fmt::format("{}: line {} after the OFF header has {} characters: expected at most 4095", path,
                                 number, *length));
    }
    return true;
  };
  const char* line = nullptr;
  std::size_t length = 0;
  for (Count i = 0; i < h.vertices; ++i) {
    if (!next_line(&line, &length)) return;  // fewer vertices than declared: assimp reads what is there
  }
  for (Count i = 0; i < h.faces; ++i) {
    if (!next_line(&line, &length)) break;  // fewer faces than declared: assimp reads what is there
    const char* q = line;
    while (*q == ' ' || *q == '\t') ++q;
    Count corners = 0;
    while (*q >= '0' && *q <= '9') corners = saturating_add(saturating_mul(corners, 10), static_cast<Count>(*q++ - '0'));
    if (corners == 0 || corners > 9) {
      throw CadError(fmt::format("{}: face {} of the OFF file (line {} after the header) has {} corners: expected 1 to 9 "
                                 "(found '{}'; assimp skips such a face, and then misreads the others)",
                                 path, i + 1, number, corners, printable(std::string(line, length), 40)));
    }
    // Each corner's index, read as assimp reads it (a word's leading digits; at a word without
    // any it stops, and reads the rest as 0). assimp takes an index past the vertices for the last
    // vertex, silently: refused here.
    for (Count c = 0; c < corners; ++c) {
      while (*q == ' ' || *q == '\t') ++q;
      if (*q < '0' || *q > '9') {
        // Fewer indices on the line than its count: assimp reads on past the line's end and
        // out of its buffer (a fuzz finding, tests/fuzz/findings). Refused.
        throw CadError(fmt::format("{}: face {} of the OFF file (line {} after the header) has {} corners but {} "
                                   "indices: found '{}'",
                                   path, i + 1, number, corners, c, printable(std::string(line, length), 40)));
      }
      Count index = 0;
      while (*q >= '0' && *q <= '9') index = saturating_add(saturating_mul(index, 10), static_cast<Count>(*q++ - '0'));
      if (index >= h.vertices) {
        throw CadError(fmt::format("{}: face {} of the OFF file (line {} after the header) names vertex {}, but the file "
                                   "declares {} vertices (0 to {}): found '{}'", path, i + 1, number, index, h.vertices,
                                   h.vertices - 1, printable(std::string(line, length), 40)));
      }
    }
  }
}

void check_off_counts(const std::string& path, Count size) {
  // The whole file, as assimp reads it (its reader takes the file into memory too).
  std::ifstream in(path, std::ios::binary);
  const std::string buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  OffHeader h;
  if (!parse_off_header(buf, &h)) return;
  if (h.dimension_wrapped) {
    throw CadError(fmt::format("{}: the nOFF header's dimension is past 2^32 (assimp would read it as {} and the numbers "
                               "after it as the counts): expected 3 or 4",
                               path, h.dimension_as_read));
  }
  const Count available = size - std::min(size, h.data_offset);
  // Each vertex line holds its coordinates, each face line at least its corner count; every
  // line but the last ends in a line break.
  const Count min_face_bytes = 2;
  const Count budget = saturating_add(available, 1);
  const Count face_bytes = saturating_mul(h.faces, min_face_bytes);
  const Count need = saturating_add(saturating_mul(h.vertices, h.min_vertex_bytes), face_bytes);
  if (need <= budget) {
    check_off_body(path, buf, h);
    return;
  }
  const Count room_vertices = face_bytes >= budget ? 0 : (budget - face_bytes) / h.min_vertex_bytes;
  if (h.vertices > room_vertices) {
    throw CadError(fmt::format(
        "{}: the OFF header declares {} vertices (and {} faces), but the file's {} bytes after the header can hold at "
        "most {} vertices (an ASCII vertex takes at least {} bytes): its counts are wrong or the file is truncated",
        path, h.vertices, h.faces, available, room_vertices, h.min_vertex_bytes));
  }
  const Count vertex_bytes = saturating_mul(h.vertices, h.min_vertex_bytes);
  throw CadError(fmt::format(
      "{}: the OFF header declares {} faces (and {} vertices), but the file's {} bytes after the header can hold at "
      "most {} faces after its vertices (a face line takes at least {} bytes): its counts are wrong or the file is "
      "truncated",
      path, h.faces, h.vertices, available, (budget - std::min(budget, vertex_bytes)) / min_face_bytes, min_face_bytes));
}

// PLY: the header as assimp 5.2's reader (PlyParser.cpp) reads it, so that the counts checked
// are the counts it will use. Its rules, which are not the PLY specification's:
//  - line 1 starts with "ply" (either case), line 2 is "format ascii ..." or "format binary_...";
//    otherwise assimp refuses the file itself;
//  - an "element" line, and a "comment" line between elements (assimp reads those as elements
//    too), start an element: a name assimp knows (vertex, face, tristrips, edge, material) takes
//    its count from the next word, any other name from its own leading digits (so "element camera
//    2" has 0 instances, "comment 5 apples" 5);
//  - the "property" lines after it are its properties; a comment among them is skipped, a
//    property of an unknown type is dropped and ends them, any other line ends them too;
//  - every other line (Blender 2.47 writes "Created by Blender3D 247 ..." without "comment") is
//    ignored, up to "end_header".
struct PlyProperty {
  bool list = false;
  Count size = 0;        // a scalar's size, or a list's items' (binary)
  Count count_size = 0;  // a list's length's size (binary)
  std::string count_type;  // a list's length's type, as written
};

struct PlyElement {
  std::string name;
  Count count = 0;
  bool count_from_name = false;  // a name assimp does not know: its count is the name's digits
  bool parsed = false;   // ASCII: assimp parses its lines (a known name with properties), else skips them
  int line = 0;          // its line in the header
  Count min_bytes = 0;   // the fewest bytes one element can take in the file's encoding
  std::vector<PlyProperty> properties;
};

Count ply_type_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32" || type == "float" || type == "float32") return 4;
  if (type == "double" || type == "float64" || type == "double64") return 8;
  return 0;
}
bool ply_type_signed(const std::string& t) {
  return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
}
bool ply_type_real(const std::string& t) {
  return t == "float" || t == "float32" || t == "double" || t == "float64" || t == "double64";
}

std::string element_noun(const PlyElement& e, Count n) {
  if (e.name == "vertex") return n == 1 ? "vertex" : "vertices";
  if (e.name == "face") return n == 1 ? "face" : "faces";
  return fmt::format("'{}' element{}", printable(e.name, 24), n == 1 ? "" : "s");
}

// A list's length as assimp reads it from an ASCII word, as an unsigned 32-bit number: an
// unsigned type's leading digits, a signed type's sign and digits (-1 becomes 2^32 - 1), a real
// type's value. Saturated past 2^32 (refused by the length check, never wrapped).
Count ascii_list_length(const std::string& word, const std::string& type) {
  if (ply_type_real(type)) {
    const double v = std::strtod(word.c_str(), nullptr);
    if (!(v >= 0)) return kHuge;  // negative or NaN: assimp's conversion to unsigned is undefined
    return v >= 1.8e19 ? kHuge : static_cast<Count>(v);
  }
  std::size_t k = 0;
  bool negative = false;
  if (ply_type_signed(type) && k < word.size() && (word[k] == '-' || word[k] == '+')) negative = word[k++] == '-';
  const auto digits = leading_count(word.substr(k));
  if (!digits) return 0;  // no digits: assimp reads 0
  if (negative && *digits != 0) return *digits <= (Count(1) << 32) ? (Count(1) << 32) - *digits : kHuge;
  return *digits;
}

// The data after a PLY header, element by element: every list's length must fit in what is left
// of the file (assimp reserves room for a list's declared length before reading its items, so a
// face claiming billions of corners takes gigabytes and minutes). Nothing else is judged here.
void check_ply_lists(const std::string& path, ByteReader& r, const std::vector<PlyElement>& elements, bool binary,
                     bool big_endian) {
  bool has_list = false;
  for (const auto& e : elements)
    for (const auto& p : e.properties) has_list = has_list || p.list;
  if (!has_list) return;  // the counts alone bound the data, checked already
  const std::string data = r.rest();
  std::size_t at = 0;
  auto fail = [&](const PlyElement& e, Count i, const std::string& length, Count left) {
    throw CadError(fmt::format("{}: PLY element {} {} (of {}) has a list of {} items, but {} only {} {}", path,
                               printable(e.name, 24), i, e.count, length, binary ? "the file has" : "its line has", left,
                               binary ? "bytes left" : "numbers after the length"));
  };
  if (binary) {
    auto read_count = [&](const PlyProperty& p) {
      Count v = 0;
      for (Count k = 0; k < p.count_size; ++k) {
        const Count byte = static_cast<unsigned char>(data[at + (big_endian ? k : p.count_size - 1 - k)]);
        v = v << 8 | byte;
      }
      at += p.count_size;
      // assimp converts a signed length to unsigned 32 bits: -1 is 2^32 - 1.
      const Count sign_bit = Count(1) << (8 * p.count_size - 1);
      if (ply_type_signed(p.count_type) && (v & sign_bit)) v = (Count(1) << 32) - ((Count(1) << (8 * p.count_size)) - v);
      return v;
    };
    for (const auto& e : elements) {
      for (Count i = 0; i < e.count; ++i) {
        for (const auto& p : e.properties) {
          const Count left = data.size() - at;
          if (!p.list) {
            if (p.size > left) return;  // short data: assimp reports it
            at += p.size;
            continue;
          }
          if (p.count_size > left) return;
          const Count length = read_count(p);
          if (saturating_mul(length, p.size) > data.size() - at) fail(e, i, std::to_string(length), data.size() - at);
          at += length * p.size;
        }
      }
    }
    return;
  }
  // ASCII: one element per line, as assimp reads it (a line at a time; a line break is '\n' or
  // '\r'). It skips the lines of an element it does not parse.
  std::size_t line_number = 0;
  auto next_line = [&](std::string* line) {
    while (at < data.size() && (data[at] == '\r' || data[at] == '\n')) {
      if (data[at] == '\n') ++line_number;
      ++at;
    }
    if (at >= data.size()) return false;
    const std::size_t end = data.find_first_of("\r\n", at);
    *line = data.substr(at, end == std::string::npos ? std::string::npos : end - at);
    at = end == std::string::npos ? data.size() : end;
    return true;
  };
  // A word assimp's number readers advance over: a sign, a digit or a '.' first. At any other
  // word they stop, and read every later value on the line as 0.
  auto numeric = [](const std::string& t) {
    return !t.empty() && (std::isdigit(static_cast<unsigned char>(t[0])) || t[0] == '-' || t[0] == '+' || t[0] == '.');
  };
  std::string line, token;
  for (const auto& e : elements) {
    for (Count i = 0; i < e.count; ++i) {
      if (!next_line(&line)) return;  // short data
      if (!e.parsed) continue;
      std::istringstream words(line);
      std::vector<std::string> numbers;
      while (words >> token) numbers.push_back(token);
      std::size_t k = 0;
      for (const auto& p : e.properties) {
        if (k >= numbers.size() || !numeric(numbers[k])) break;  // the rest of the line reads as 0
        if (!p.list) {
          ++k;
          continue;
        }
        const Count length = ascii_list_length(numbers[k], p.count_type);
        const std::size_t items_left = numbers.size() - k - 1;
        if (length > items_left) {
          fail(e, i, length == kHuge ? fmt::format("'{}'", printable(numbers[k], 30)) : std::to_string(length), items_left);
        }
        k += 1 + static_cast<std::size_t>(length);
      }
    }
  }
}

void check_ply_counts(const std::string& path, Count size) {
  ByteReader r(path);
  if (!r.ok()) return;
  auto line = [&](std::string* l) {
    l->clear();
    int c;
    while ((c = r.get()) != std::char_traits<char>::eof() && c != '\n') {
      if (l->size() < 4096) l->push_back(static_cast<char>(c));
    }
    while (!l->empty() && (l->back() == ' ' || l->back() == '\t' || l->back() == '\r')) l->pop_back();
    return c != std::char_traits<char>::eof() || !l->empty();
  };
  std::string l;
  // The header is checked whole before assimp reads it: assimp 5.2 reads past the end of a header
  // that never ends or holds control characters (SEGV), and seeks forever after "ply" and NULs.
  auto bad = [&](int n, const std::string& expected) {
    throw CadError(fmt::format("{}: line {} of the PLY header: expected {}, found '{}'", path, n, expected,
                               printable(l, 80)));
  };
  auto text_line = [&](int n) {
    for (const char ch : l) {
      const unsigned char c = static_cast<unsigned char>(ch);
      if ((c < 0x20 && c != '\t') || c == 0x7f) bad(n, "a line of text (no control characters)");
    }
  };
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  if (!line(&l) || lower(l.substr(0, 3)) != "ply") return;  // not PLY: assimp says so itself
  text_line(1);
  std::string keyword, word;
  if (!line(&l)) return;
  text_line(2);
  {
    std::istringstream words(l);
    words >> keyword >> word;
  }
  if (keyword != "format" || (word != "ascii" && word.rfind("binary_", 0) != 0)) return;  // assimp refuses it itself
  const bool binary = word != "ascii";
  const bool big_endian = binary && word.size() > 7 && (word[7] == 'b' || word[7] == 'B');
  std::vector<PlyElement> elements;
  bool in_properties = false, ended = false;
  for (int n = 3; line(&l); ++n) {
    text_line(n);
    std::istringstream words(l);
    keyword.clear();
    words >> keyword;
    if (in_properties) {
      if (keyword == "comment") continue;
      if (keyword == "property") {
        std::string type, item, name;
        words >> type;
        const bool list = type == "list";
        if (list) words >> type >> item;  // the list's length's type, then its items'
        words >> name;
        if (ply_type_size(type) == 0 || (list && ply_type_size(item) == 0) || name.empty()) {
          in_properties = false;  // assimp drops it, and the properties after it
          continue;
        }
        PlyElement& e = elements.back();
        e.min_bytes += binary ? ply_type_size(type) : 2;  // ASCII: a number and its separator
        e.properties.push_back(list ? PlyProperty{true, ply_type_size(item), ply_type_size(type), type}
                                    : PlyProperty{false, ply_type_size(type), 0, ""});
        continue;
      }
      in_properties = false;  // and the line is read as one between elements
    }
    if (keyword == "end_header") {
      ended = true;
      break;
    }
    if (keyword != "element" && keyword != "comment") continue;  // ignored by assimp
    PlyElement e;
    e.line = n;
    if (!(words >> e.name)) continue;  // no name: not an element to assimp
    const bool known = e.name == "vertex" || e.name == "face" || e.name == "tristrips" || e.name == "edge" ||
                       e.name == "material";
    if (known) {
      std::string count;
      if (!(words >> count)) continue;  // no count: not an element to assimp
      e.count = leading_count(count).value_or(0);
    } else if (e.name != "TextureFile") {
      e.count = leading_count(e.name).value_or(0);
      e.count_from_name = true;
    }
    e.parsed = known;
    elements.push_back(e);
    in_properties = e.name != "TextureFile";  // assimp reads no properties after a TextureFile line
  }
  if (!ended) {
    throw CadError(fmt::format("{}: the PLY header never ends: expected an 'end_header' line, found the end of the file", path));
  }
  const Count available = size - std::min(size, r.offset());
  Count need = 0;
  for (auto& e : elements) {
    e.parsed = e.parsed && !e.properties.empty();
    // An element takes some room, even without properties: a byte (binary), a line (ASCII).
    if (!binary && !e.parsed) e.min_bytes = 1;
    e.min_bytes = std::max<Count>(e.min_bytes, 1);
    need = saturating_add(need, saturating_mul(e.count, e.min_bytes));
  }
  // An ASCII file's last line may lack its line break.
  if (need <= saturating_add(available, binary ? 0 : 1)) {
    check_ply_lists(path, r, elements, binary, big_endian);
    return;
  }
  // Name the element whose count is the most beyond what the file can hold.
  const PlyElement* worst = nullptr;
  Count worst_need = 0;
  for (const auto& e : elements) {
    const Count n = saturating_mul(e.count, e.min_bytes);
    if (!worst || n > worst_need) worst = &e, worst_need = n;
  }
  const Count others = need - worst_need;
  const Count budget = saturating_add(available, binary ? 0 : 1);
  const Count room = others >= budget ? 0 : (budget - others) / worst->min_bytes;
  const std::string count = worst->count == kHuge ? std::string("over 1.8e19") : std::to_string(worst->count);
  const std::string declared =
      worst->count_from_name
          ? fmt::format("line {} of the PLY header, '{}', declares {} {} (assimp reads the count of an element it does "
                        "not know from its name's digits)",
                        worst->line, printable(worst->name, 40), count, element_noun(*worst, worst->count))
          : fmt::format("the PLY header declares {} {} (element {} {})", count, element_noun(*worst, worst->count),
                        printable(worst->name, 24), count);
  throw CadError(fmt::format(
      "{}: {}, but the {} bytes after the header can hold at most {} ({} {} takes at least {} byte{}): the header's "
      "counts are wrong or the file is truncated",
      path, declared, available, room, binary ? "a binary" : "an ASCII", element_noun(*worst, 1), worst->min_bytes,
      worst->min_bytes == 1 ? "" : "s"));
}

// STL: binary is an 80-byte header, a 32-bit triangle count n and n records of 50 bytes, so its
// size is exactly 84 + 50 n. ASCII starts with "solid" and is text. A binary header may itself
// start with "solid": a file with binary bytes near its start is judged as binary.
void check_stl_counts(const std::string& path, Count size) {
  std::ifstream in(path, std::ios::binary);
  std::string head(static_cast<std::size_t>(std::min<Count>(size, 1024)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::size_t first = 0;
  while (first < head.size() && is_space(static_cast<unsigned char>(head[first]))) ++first;
  const bool says_solid = head.compare(first, 5, "solid") == 0;
  bool binary_bytes = false;
  for (const char ch : head) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == 0 || (c < 0x20 && !is_space(c)) || c == 0x7f) binary_bytes = true;
  }
  if (says_solid && !binary_bytes) return;  // ASCII: no count to trust
  if (size < 84) {
    throw CadError(fmt::format("{}: a binary STL needs at least its 84-byte header (80 bytes, then the triangle count), "
                               "but the file has {} bytes (and it is not an ASCII STL, which starts with 'solid')",
                               path, size));
  }
  const unsigned char* c = reinterpret_cast<const unsigned char*>(head.data()) + 80;
  const Count n = Count(c[0]) | Count(c[1]) << 8 | Count(c[2]) << 16 | Count(c[3]) << 24;  // little-endian
  const Count expected = 84 + 50 * n;
  if (expected == size) return;
  throw CadError(fmt::format(
      "{}: the binary STL header declares {} triangles, which take 84 + 50 x {} = {} bytes, but the file has {} bytes: "
      "room for {} whole triangles (the file is truncated or its count is wrong)",
      path, n, n, expected, size, (size - 84) / 50));
}

void check_declared_counts(const std::string& path, const std::string& format, Count size) {
  if (format == "OFF") check_off_counts(path, size);
  if (format == "PLY") check_ply_counts(path, size);
  if (format == "STL") check_stl_counts(path, size);
}

// Every face has corners, and every corner is one of its mesh's vertices.
void check_faces(const aiScene* scene, const std::string& path) {
  for (unsigned k = 0; k < scene->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[k];
    if (!m) throw CadError(fmt::format("{}: mesh {} is missing", path, k));
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices == 0 || !face.mIndices) {
        throw CadError(fmt::format("{}: face {} of mesh {} has no corners", path, f, k));
      }
      for (unsigned i = 0; i < face.mNumIndices; ++i) {
        if (face.mIndices[i] >= m->mNumVertices) {
          throw CadError(fmt::format("{}: face {} of mesh {} names vertex {}, but the mesh has {} vertices", path, f, k,
                                     face.mIndices[i], m->mNumVertices));
        }
      }
    }
  }
}

// Every vertex is a finite point within kMaxCoordinate_m of the origin, in metres. NaN and inf
// make CGAL abort with its own assertion text, and no real part of a 0.1 m robot is 1000 km
// across. The bound also keeps every later step finite: mesh_health's vertex key (x 1e12, to a
// long long) stays below 9.2e18, and the inertia's fifth powers below 1e30.
constexpr double kMaxCoordinate_m = 1e6;

// `where` names the coordinates: as read (scaled by `scale` to metres) or after the node transforms.
void check_vertex(const std::string& path, const std::string& mesh, unsigned index, const aiVector3D& v, double scale,
                  const char* unit, const char* where) {
  const double c[3] = {v.x * scale, v.y * scale, v.z * scale};
  for (int k = 0; k < 3; ++k) {
    if (std::isfinite(c[k]) && std::abs(c[k]) <= kMaxCoordinate_m) continue;
    const char* what = std::isnan(c[k])      ? "not a number"
                       : !std::isfinite(c[k]) ? "infinite (or past the 3.4e38 of assimp's single precision)"
                                              : "too far out";
    throw CadError(fmt::format("{}: vertex {} of {} is ({:g}, {:g}, {:g}) {}{}: its {} coordinate is {}; expected finite "
                               "coordinates within {:g} m of the origin ({:g} {})",
                               path, index, mesh, v.x, v.y, v.z, unit, where, "xyz"[k], what, kMaxCoordinate_m,
                               kMaxCoordinate_m / scale, unit));
  }
}

void check_vertices(const aiScene* scene, const std::string& path, double scale, const char* unit) {
  for (unsigned k = 0; k < scene->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[k];
    const std::string name = m->mName.length ? fmt::format("mesh {} ('{}')", k, printable(m->mName.C_Str(), 40))
                                              : fmt::format("mesh {}", k);
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
      try {
        check_vertex(path, name, i, m->mVertices[i], scale, unit, "");
      } catch (const CadError& e) {
        // Which face uses it: assimp numbers the vertices of OBJ, STL and OFF by face corner.
        for (unsigned f = 0; f < m->mNumFaces; ++f)
          for (unsigned c = 0; c < m->mFaces[f].mNumIndices; ++c)
            if (m->mFaces[f].mIndices[c] == i) throw CadError(fmt::format("{} (vertex {} is corner {} of face {})", e.what(), i, c, f));
        throw;
      }
    }
  }
}

void collect(const std::string& path, const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
             double scale, const char* unit, std::vector<CadPart>* parts) {
  const aiMatrix4x4 X = parent * node->mTransformation;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
    CadPart part;
    part.name = m->mName.length ? m->mName.C_Str() : node->mName.C_Str();
    if (part.name.empty()) part.name = fmt::format("mesh{}", parts->size());
    part.mesh.name = part.name;
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
      const aiVector3D p = X * m->mVertices[i];
      // The file's own coordinates were checked; a node transform can still take them out.
      check_vertex(path, fmt::format("part '{}'", printable(part.name, 40)), i, p, scale, unit, " after the file's node transforms");
      part.mesh.vertices.emplace_back(p.x * scale, p.y * scale, p.z * scale);
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: not part of a surface
      part.mesh.triangles.push_back({static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                                     static_cast<int>(face.mIndices[2])});
    }
    if (!part.mesh.triangles.empty()) parts->push_back(std::move(part));
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(path, scene, node->mChildren[c], X, scale, unit, parts);
}
}  // namespace

double metres_per(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMetre: return 1.0;
    case LengthUnit::kInch: return units::in_to_m(1.0);
    default: return units::mm_to_m(1.0);
  }
}

const char* unit_name(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMetre: return "m";
    case LengthUnit::kInch: return "in";
    default: return "mm";
  }
}

std::optional<LengthUnit> parse_unit(const std::string& s) {
  if (s == "mm") return LengthUnit::kMillimetre;
  if (s == "m") return LengthUnit::kMetre;
  if (s == "in") return LengthUnit::kInch;
  return std::nullopt;
}

CadFile read_mesh_file(const std::string& path, LengthUnit units_if_unstated) {
  try {
    check_input_file(path, kMaxCadBytes, "mesh file");
  } catch (const InputFileError& e) {
    throw CadError(e.what());
  }
  if (std::filesystem::file_size(path) == 0) throw CadError(fmt::format("{}: the file is empty", path));
  const std::string ext = extension(path);
  CadFile out;
  out.file = path;
  out.format = ext == ".stl" ? "STL" : ext == ".obj" ? "OBJ" : ext == ".ply" ? "PLY" : ext == ".off" ? "OFF"
             : (ext == ".gltf" || ext == ".glb") ? "glTF" : ext == ".3mf" ? "3MF" : ext.substr(ext.empty() ? 0 : 1);
  // Units: glTF 2.0 is metres by specification; 3MF's default unit is the millimetre.
  if (out.format == "glTF") {
    out.units = LengthUnit::kMetre;
    out.units_from_file = true;
    out.file_unit = "m";
  } else if (out.format == "3MF") {
    out.units = LengthUnit::kMillimetre;
    out.units_from_file = true;
    out.file_unit = "mm";
  } else {
    out.units = units_if_unstated;
  }
  check_declared_counts(path, out.format, std::filesystem::file_size(path));
  Assimp::Importer importer;
  const unsigned flags = aiProcess_Triangulate | aiProcess_ValidateDataStructure;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Read first, check the faces, then post-process: assimp 5.2's triangulation aborts the
  // process (an assertion) on a face without corners and reads out of bounds on a corner index
  // beyond the vertices, both of which a malformed file can hold.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    // assimp's own reason, or (it gives none for a glTF scene without nodes) what it returned.
    const std::string why = importer.GetErrorString();
    throw CadError(fmt::format("{}: cannot read the mesh: {}", path,
                               !why.empty() ? why
                               : !scene     ? std::string("assimp gave no reason")
                                            : std::string("assimp read no complete scene (no root node, or no meshes)")));
  }
  check_faces(scene, path);
  check_vertices(scene, path, metres_per(out.units), unit_name(out.units));
  scene = importer.ApplyPostProcessing(flags);
  if (!scene || !scene->mRootNode) {
    throw CadError(fmt::format("{}: cannot read the mesh: {}", path, importer.GetErrorString()));
  }
  collect(path, scene, scene->mRootNode, aiMatrix4x4(), metres_per(out.units), unit_name(out.units), &out.parts);
  for (auto& p : out.parts) p.merged_vertices = merge_exact_positions(&p.mesh);
  if (out.parts.empty()) throw CadError(fmt::format("{}: the file holds no triangles", path));
  return out;
}

bool is_step_path(const std::string& path) {
  const std::string ext = extension(path);
  return ext == ".step" || ext == ".stp";
}

CadFile read_cad(const std::string& path, LengthUnit units_if_unstated, const Tessellation& tol) {
  if (is_step_path(path)) return read_step(path, tol);
  return read_mesh_file(path, units_if_unstated);
}

}  // namespace stewie::geometry
