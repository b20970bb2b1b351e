#pragma once
// The checks every reader of a user's file makes before it reads a byte: the path names a
// regular file (not a folder, a FIFO, /dev/zero or /dev/urandom, which would hang a reader or
// feed it forever), of a size within the reader's limit, and, for text formats, text.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace stewie::geometry {

/// A user's file that cannot be read as it is: the message names the file and says why.
class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Size limits, by kind of file. Each is far past any real file of its kind (the reference
/// study is 6 kB, a 10-minute OpenRocket export at 1 ms steps about 60 MB, the reference STEP
/// 1.4 MB) and short of what the reader's memory would make of it.
inline constexpr std::uintmax_t kMaxConfigBytes = std::uintmax_t{16} << 20;  ///< a study or robot file
inline constexpr std::uintmax_t kMaxTableBytes = std::uintmax_t{1} << 30;    ///< a CSV: profile, base motion
inline constexpr std::uintmax_t kMaxCadBytes = std::uintmax_t{1} << 30;      ///< a STEP or mesh file

/// Throws InputFileError, naming `what` ("study file", "robot file", "OpenRocket CSV") and the
/// path, when the path does not exist, is not a regular file, or has more than max_bytes.
void check_input_file(const std::string& path, std::uintmax_t max_bytes, const char* what);

/// check_input_file(), and the file is text: a NUL byte or mostly control bytes in its first
/// 64 kB says binary ("... is a binary file, not a <what>"), never echoed.
void check_text_file(const std::string& path, std::uintmax_t max_bytes, const char* what);

/// check_text_file(), then the whole file.
std::string read_text_file(const std::string& path, std::uintmax_t max_bytes, const char* what);

}  // namespace stewie::geometry
