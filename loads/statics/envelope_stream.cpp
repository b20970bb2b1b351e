#include "loads/statics/envelope_stream.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>

namespace stewie::loads::envelope_internal {

void GzipMember::deflate_text(int flush) {
  zs_.next_in = reinterpret_cast<Bytef*>(text_.get());
  zs_.avail_in = static_cast<uInt>(size_);
  int rc = Z_OK;
  do {
    const std::size_t have = out_.size();
    out_.resize(have + size_ / 2 + 4096);
    zs_.next_out = reinterpret_cast<Bytef*>(&out_[have]);
    zs_.avail_out = static_cast<uInt>(out_.size() - have);
    rc = deflate(&zs_, flush);
    out_.resize(out_.size() - zs_.avail_out);
  } while (zs_.avail_in > 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
  size_ = 0;
}

std::string temporary_csv_path(const std::string& name) {
  static std::atomic<int> counter{0};
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
  if (ec) dir = ".";
  return (dir / fmt::format("stewie-envelope-{}-{}-{}.csv.gz", getpid(), counter++, name)).string();
}

}  // namespace stewie::loads::envelope_internal
