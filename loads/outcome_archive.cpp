#include "loads/outcome_archive.h"

#include <fmt/format.h>

#include "loads/archive.h"

namespace stewie::loads {
namespace {

// The fields every outcome has; its kind's own follow (Outcome::save_results).
template <class A>
void io_common(A& a, Outcome& o) {
  fields(a, o.name, o.type, o.verdict, o.error, o.headline, o.governing, o.sizing, o.elapsed_s);
}

}  // namespace

std::string save_outcome(const Outcome& o) {
  ArchiveWriter w;
  std::string type = o.type;
  io(w, type);
  io_common(w, const_cast<Outcome&>(o));  // a writer only reads the fields
  o.save_results(w);
  return std::move(w.out);
}

void load_outcome(std::string_view bytes, Outcome& into) {
  ArchiveReader r(bytes);
  std::string type;
  io(r, type);
  if (type != into.type) {
    throw std::runtime_error(
        fmt::format("outcome archive: an outcome of type '{}' loaded into one of type '{}'", type, into.type));
  }
  io_common(r, into);
  into.load_results(r);
  if (!r.done()) throw std::runtime_error("outcome archive: bytes left over after the outcome's fields");
}

}  // namespace stewie::loads
