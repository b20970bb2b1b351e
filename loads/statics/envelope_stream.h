#pragma once
// The envelope's results stream (inside loads/statics/envelope*.cpp only): rows printed into a
// buffer and deflated into gzip members, one member per block of poses, so that blocks
// compressed on different threads are appended in grid order into one valid .gz.

#include <zlib.h>

#include <charconv>
#include <memory>
#include <string>

namespace stewie::loads::envelope_internal {

// Rows are compressed in chunks of this much text; a block of poses becomes one gzip member.
inline constexpr std::size_t kTextChunk = 256 * 1024;
inline constexpr std::size_t kMaxRow = 512;
// zlib's fastest level: the rows are the bulk of a sweep's time, and on them level 1 writes
// about 14 % more bytes than the default level 6 at nearly 4 times its speed.
inline constexpr int kGzipLevel = 1;


inline char* put(char* p, double v, int digits) { return std::to_chars(p, p + 40, v, std::chars_format::general, digits).ptr; }
inline char* put(char* p, long long v) { return std::to_chars(p, p + 24, v).ptr; }
inline char* put(char* p, const std::string& s) { return std::copy(s.begin(), s.end(), p); }
inline char* put(char* p, char ch) {
  *p = ch;
  return p + 1;
}

// Rows of one block, deflated as they come into one gzip member. Members concatenate into a
// valid .gz (RFC 1952), so blocks compressed on different threads are simply appended in
// order.
class GzipMember {
 public:
  GzipMember() : text_(new char[kTextChunk + kMaxRow]) {
    if (deflateInit2(&zs_, kGzipLevel, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw std::bad_alloc();
  }
  ~GzipMember() { deflateEnd(&zs_); }
  GzipMember(const GzipMember&) = delete;
  GzipMember& operator=(const GzipMember&) = delete;

  char* row() { return text_.get() + size_; }  // room for kMaxRow characters
  void end_row(char* end) {
    size_ = static_cast<std::size_t>(end - text_.get());
    if (size_ >= kTextChunk) deflate_text(Z_NO_FLUSH);
  }
  void append(const std::string& s) { end_row(put(row(), s)); }
  std::string finish() {
    deflate_text(Z_FINISH);
    return std::move(out_);
  }

 private:
  void deflate_text(int flush);
  z_stream zs_{};
  std::unique_ptr<char[]> text_;
  std::size_t size_ = 0;
  std::string out_;
};

// A file in the temporary folder (the run's own: TMPDIR, studies/run/scratch_dir.h) for the
// rows of an envelope that keeps none in its report, or of another rank's share.
std::string temporary_csv_path(const std::string& name);

}  // namespace stewie::loads::envelope_internal
